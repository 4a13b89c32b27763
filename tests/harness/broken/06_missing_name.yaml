# error: missing required key 'name'
duration_s: 5
