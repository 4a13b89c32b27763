# Three copies of fig8 with its own seed, run at once (hil sweep --jobs 3) by the isolation test:
# parallel runs that shared a bus, or disturbed each other's lockstep, would not log the same bytes.
sweep:
  name: parallel_fig8
  base: ../../../scenarios/fig8_wall_contact.yaml
  repeat: 3
