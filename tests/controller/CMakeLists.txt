# Unit tests of controller/ (one suite per stage).
