# error: walls[0].stiffnes: unknown key
name: x
duration_s: 5
walls:
  - name: w
    stiffnes: 1000
