# Tests of the DroneCAN codec and catalog.
