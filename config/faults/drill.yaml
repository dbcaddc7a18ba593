# A fault drill for `wetexplorer simulate mission --faults config/faults/drill.yaml`:
# each fault is switched on in the twin when the mission reaches its phase
# (the occurrence-th time it enters that state) plus at_s, for duration_s
# (0: to the end). The robot is not told; the output grades what it did
# against the fault's rule (README "Fault injection").
#   kind: gnss_outage | rtk_float | imu_freeze | slip_patch | lift_stall |
#         analyzer_silent | camera_blackout | disk_full
#   phase: "" (from the mission's start) | positioning | navigating |
#          targeting | sampling | returning
faults:
  - {kind: gnss_outage, phase: navigating, occurrence: 2, at_s: 3, duration_s: 30}
  - {kind: slip_patch, phase: navigating, occurrence: 3, at_s: 2, duration_s: 20, slip: 0.5}
  - {kind: analyzer_silent, phase: sampling, occurrence: 3, at_s: 20, duration_s: 30}
  - {kind: disk_full, phase: sampling, occurrence: 4, at_s: 5, duration_s: 60}
  - {kind: rtk_float, phase: returning, at_s: 3, duration_s: 30}
