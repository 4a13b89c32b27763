# error: 53_bus_interface_name_too_long.yaml:5:15: buses.instrument: bus URI 'socketcan:abcdefghijklmnop'
name: x
duration_s: 0.5
buses:
  instrument: socketcan:abcdefghijklmnop
