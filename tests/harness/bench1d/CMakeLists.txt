# Tests of the 1-D benchmark (hil bench1d).
