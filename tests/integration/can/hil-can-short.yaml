# One short trial for the CAN hardware-in-the-loop test (tests/integration/can):
# 40 % BL (56 N, Table 3.3) by the default walker over 5 m of the walkway,
# stopped after the walk; no reel. About 9 s of real time.
name: hil-can-short
description: "Short 40 % BL trial (5 m walk) for HIL against the in-process plant"
seed: 3
end_time_s: 9
walk:
  distance_m: 5.0
script:
  - {t_s: 1.0, command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 8.0, command: stop}
