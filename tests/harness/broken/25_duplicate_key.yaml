# error: duplicate key
name: x
duration_s: 5
mode: lockstep
mode: realtime
