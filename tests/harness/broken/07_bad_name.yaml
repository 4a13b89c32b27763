# error: name: use 1..64 characters
name: my scenario
duration_s: 5
