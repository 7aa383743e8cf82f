# Wire faults on the CAN link (tests/integration/can), during one 10 m walk
# at 40 % BL (56 N, Table 3.3), the motor on the CiA 402 drive behind the
# slcan adapter (gpt-plant --actuators can):
#   1.0 s  start trial 1
#   3.0 s  can_unplug 0.3 s: the adapter's pty is closed, then a new one
#          appears behind the same link; the drive behind it takes its
#          torque away at its RPDO deadline (50 ms); the trial ends on the
#          device fault and gptd's canopen driver brings the drive up again
#   4.5 s  start trial 2 (the drive is back)
#   7.5 s  wire_corrupt 0.8 s: every byte on all three wires corrupted
#          with probability 0.02. The slcan line has no checksum of its
#          own: a damaged hex digit can still make a well-formed frame, e.g.
#          a TPDO whose statusword says the drive left Operation enabled,
#          which the master takes for what it says: a device fault, the
#          outputs off, the drive brought up again after the storm. Frames
#          that do not parse are counted as bad.
# No Stop in the script: the trial the storm ends is over by then (a Stop
# in Idle is refused), one that survives ends with the run. About 10 s of
# real time.
name: hil-can-unplug
description: "Unplug and replug of the CAN adapter mid-walk, the next trial after it, a corrupted-byte storm"
seed: 5
end_time_s: 10
faults:
  - {t_s: 3.0, duration_s: 0.3, kind: can_unplug}
  - {t_s: 7.5, duration_s: 0.8, kind: wire_corrupt, value: 0.02}
script:
  - {t_s: 1.0, command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 4.5, command: start, subject: 0, percent_bl: 40, baseline_N: 140}
