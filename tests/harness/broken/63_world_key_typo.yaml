# error: 5:3: vehicle.mass_gk: unknown key (did you mean 'mass_kg'?)
name: x
duration_s: 5
vehicle:
  mass_gk: 1.2
