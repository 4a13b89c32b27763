# error: broken/31_fault_no_kind.yaml:5:5: faults[0]: a fault needs one kind
name: x
duration_s: 5
faults:
  - at_s: 1
