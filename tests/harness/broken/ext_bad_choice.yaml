# error: harness.controller: must be spawn, external or external=NODE_ID
name: x
duration_s: 5
buses: {vehicle: simbus:board}
harness:
  controller: external=200
