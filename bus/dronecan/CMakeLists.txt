# hil_dronecan: the DroneCAN (UAVCAN v0) codec and the vehicle message catalog, on top of hil_bus.
