# error: expect[0].stat: 'contact_force' is a built-in metric
name: x
duration_s: 5
expect:
  - metric: contact_force
    stat: max
    max: 1
