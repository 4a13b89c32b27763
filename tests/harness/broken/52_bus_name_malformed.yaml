# error: 52_bus_name_malformed.yaml:4:18: buses.vehicle: simbus name 'x/y' is invalid
name: x
duration_s: 0.5
buses: {vehicle: "simbus:x/y"}
