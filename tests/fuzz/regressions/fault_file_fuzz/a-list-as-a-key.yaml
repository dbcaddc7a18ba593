faults:
  - {kind: lift_stall, [1, 2]: 3}
