# The sweep timed by bench_sweep: 8 runs of a 6 s hover (8 seeds), the same work in every run.
sweep:
  name: bench_sweep
  base: ../../../scenarios/hover.yaml
  seeds: {count: 8, start: 1}
  set:
    duration_s: 6
    expect[metric=position_error].window_s: [4, 6]
    expect[name=never above 1.02 m].window_s: [4, 6]
    expect[name=never below 0.98 m].window_s: [4, 6]
    expect[metric=q_x].window_s: [4, 6]
    expect[metric=q_y].window_s: [4, 6]
