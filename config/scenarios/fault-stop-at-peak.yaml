# Stop pressed in the middle of a resisted step at full force (DESIGN §9.8).
# A healthy walker (the default subject) walks away against 140 N (100 % of
# the 140 N baseline, §3.4.1, the largest force the core accepts); the
# operator presses Stop at 5.2 s, inside the fourth resisted step (measured:
# brake on 4.75–5.34 s, true tension 186 N at 5.2 s), while the person leans
# into the cable. The seed drops the brake in one tick (tension 186 → 12 N
# within 150 ms, spool whipped to 99 rad/s); the core releases it over
# brake.release_time_s. The walker does not react to Stop: it finishes its
# 10 m as in default.yaml (walk end measured ≈ 13.5 s, detach ≈ 15.5 s).
#   start  1.0    (§3.3.4)
#   stop   5.2    the fault under test: mid-walk, mid-step
#   reel  22.0    after the detach (§3.3.4: "After the user is detached ... 'Reel'")
#   end   55.0    10 m at ≈ 0.40 m/s (eq. 3.3.1) = 25 s, +20 %
name: fault-stop-at-peak
description: "Stop pressed mid-walk inside a resisted step at 140 N: the brake must be released over brake.release_time_s, not dropped"
seed: 1
end_time_s: 55

rig:
  kind: gpt

faults: []

script:
  - {t_s: 1.0,  command: start, subject: 0, force_N: 140}
  - {t_s: 5.2,  command: stop}
  - {t_s: 22.0, command: reel}
