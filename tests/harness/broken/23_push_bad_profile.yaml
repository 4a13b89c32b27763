# error: pushes[0].profile
name: x
duration_s: 5
pushes:
  - profile: square
    magnitude_N: 1
