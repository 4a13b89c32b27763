# error: walls[0].normal_W
name: x
duration_s: 5
walls:
  - name: w
    normal_W: down
