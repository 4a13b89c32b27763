# error: walls[0].stiffness_N_per_m
name: x
duration_s: 5
walls:
  - name: w
    stiffness_N_per_m: -3
