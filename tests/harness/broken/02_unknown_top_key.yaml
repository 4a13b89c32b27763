# error: expct: unknown key
name: x
duration_s: 5
expct: []
