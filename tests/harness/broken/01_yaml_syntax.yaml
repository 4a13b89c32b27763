# error: YAML syntax error
name: x
duration_s: 5
walls: [ {name: a
