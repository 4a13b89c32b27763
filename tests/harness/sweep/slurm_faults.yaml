# The Slurm tier's sweep of shards that go wrong on purpose: four runs, one per shard. Shard 0 runs
# normally (a 6 s hover that passes); shard 1's node "has no hil" (the tier's stand-in exits 127
# before hil starts); shard 2's 600 s hover is cancelled while it runs; shard 3 is cancelled before it
# starts. The merged report must show runs 1 to 3 as missing or failed and fail, never pass.
sweep:
  name: slurm_faults
  base: ../../../scenarios/hover.yaml
  parameters:
    - key: duration_s
      label: dur
      values: [6, 600]
  seeds: [1, 2]
  set:
    expect[metric=position_error].window_s: [5, 6]
    expect[name=never above 1.02 m].window_s: [5, 6]
    expect[name=never below 0.98 m].window_s: [5, 6]
    expect[metric=q_x].window_s: [5, 6]
    expect[metric=q_y].window_s: [5, 6]
