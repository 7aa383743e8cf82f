# Wire faults on the HIL links (tests/integration/hil), during one 10 m walk
# at 40 % BL (56 N, Table 3.3). Each unplug is a device fault: the trial in
# progress ends with the outputs off (the brake released), the driver
# reopens its line with back-off once it is back, and the operator starts
# the next trial:
#   1.0 s  start trial 1
#   2.5 s  radio_unplug 0.3 s: the radio's pty is closed, then a new one
#          appears behind the same link
#   3.5 s  start trial 2
#   5.0 s  serial_unplug 0.3 s: the microcontroller's pty likewise
#   6.0 s  start trial 3
#   8.0 s  wire_corrupt 0.8 s: every byte on both wires corrupted with
#          probability 0.2
#   9.5 s  stop
# About 11 s of real time.
name: hil-unplug
description: "Unplug and replug of each link mid-walk, the next trial after each, a corrupted-byte storm"
seed: 5
end_time_s: 11
faults:
  - {t_s: 2.5, duration_s: 0.3, kind: radio_unplug}
  - {t_s: 5.0, duration_s: 0.3, kind: serial_unplug}
  - {t_s: 8.0, duration_s: 0.8, kind: wire_corrupt, value: 0.2}
script:
  - {t_s: 1.0, command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 3.5, command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 6.0, command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 9.5, command: stop}
