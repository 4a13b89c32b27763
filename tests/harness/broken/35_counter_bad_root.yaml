# error: expect[0].counter: a counter path starts with plant., controller. or bus.
name: x
duration_s: 5
expect:
  - counter: recorder.frames
    min: 1
