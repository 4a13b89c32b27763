# error: 47_alias_reported_at_its_key.yaml:6:3: physics.gravity_m_s2: must be in [0, 100], got 500
name: x
duration_s: &d 500
physics:
  dt_us: 1000
  gravity_m_s2: *d
