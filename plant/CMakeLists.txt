# plant/: the pure Simbody model library and the hil-plant binary. Depends on bus/ only.
