# error: faults: process: controller: the controller is external
name: x
duration_s: 5
buses: {vehicle: simbus:board}
harness:
  controller: external
faults:
  - {at_s: 2, process: controller, signal: KILL}
