# error: duration_s
name: x
duration_s: five
