# error: mode: must be one of lockstep, realtime
name: x
duration_s: 5
mode: fast
