# A metatarsal switch of the resisted shoe stuck closed (bit 0, mask 0x001)
# for 6 s of a 40 % BL trial (56 N, §3.4.1). Unlike a stuck heel, nothing in
# one foot's switches shows it: the resisted side reads "in stance" through
# the unresisted single stance, which looks like a long double support. The
# double-support bound releases the brake (DESIGN §9.7) and the pattern
# check (resisted side on through two unresisted toe-offs) raises
# switch_pattern within two strides.
#   start  1.0, stuck 3.0–9.0, stop 19.0, reel 22.0, end 55.0 (timing of default.yaml)
name: fault-stuck-toe
description: "Resisted metatarsal switch stuck on 3-9 s of a 56 N trial: bounded wrong-leg resistance, fault within two strides"
seed: 1
end_time_s: 55

rig:
  kind: gpt

faults:
  - {t_s: 3.0, duration_s: 6.0, kind: switch_stuck_on, mask: 0x001}

script:
  - {t_s: 1.0,  command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 19.0, command: stop}
  - {t_s: 22.0, command: reel}
