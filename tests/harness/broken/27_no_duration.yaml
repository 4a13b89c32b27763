# error: duration
name: x
