# controller/: the pure control library (no I/O, no clock) and the hil-controller binary.
# Depends on bus/ only.
