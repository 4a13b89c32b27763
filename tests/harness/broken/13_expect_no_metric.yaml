# error: missing required key 'metric'
name: x
duration_s: 5
expect:
  - max: 1
