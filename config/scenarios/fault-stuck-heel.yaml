# A heel switch of the resisted shoe stuck closed (bit 4, mask 0x010; the
# layout of drivers/include/gpt/backend/frame.hpp) for 3 s of a 40 % BL trial
# (56 N, §3.4.1), then free again. With Fig. 3.6's "Ron = any resisted switch
# on" the resisted side never reads off: the brake stays on through the
# unresisted single stance while the resisted foot is in the air (the seed
# core: 0.435 s per stride at up to 84 N of true tension). The core must raise
# switch_pattern at the first resisted toe-off (toes off before the heel),
# never resist while the resisted foot is in the air, and resume resistance
# gait.plausible_strides strides after the switch is free.
#   start  1.0, stuck 3.0–6.0, stop 19.0, reel 22.0, end 55.0 (timing of default.yaml)
name: fault-stuck-heel
description: "Resisted heel switch stuck on 3-6 s of a 56 N trial: fault within a stride, no resistance of the lifted foot, resumption after the switch is free"
seed: 1
end_time_s: 55

rig:
  kind: gpt

faults:
  - {t_s: 3.0, duration_s: 3.0, kind: switch_stuck_on, mask: 0x010}

script:
  - {t_s: 1.0,  command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 19.0, command: stop}
  - {t_s: 22.0, command: reel}
