# error: buses.vehicle: must name a bus
name: x
duration_s: 5
buses:
  vehicle: ''
