# The daemon's default scenario, shipped explicitly: the same values as
# gpt::plant::default_scenario() (a unit test compares the two via to_yaml).
# One trial by the default healthy walker (SubjectParams defaults: 70 kg,
# 1.2 m/s, 110 steps/min) on the GPT rig (RigParams defaults, §3.3.2).
#   1.0 s  Start at 40 % of 140 N = 56 N (§3.4.1, Table 3.3); the daemon
#          starts its first trial within 2 s.
#   walk   nominal: reaction 0.5 s + 10 m / 1.2 m/s ≈ 8.8 s; the plant's walker
#          was measured to end the walk at ≈ 13.4 s and detach at ≈ 15.4 s
#          (plant + control core, 2026-12-12, after the walker's regulator change)
#  19.0 s  Stop: ≥ 1.0 + 0.5 + 2 × 8.3 s (twice the nominal walk)
#  22.0 s  Reel, after detaching (walk end + detach_delay_s = 2 s)
#  55.0 s  end: 10 m of cable at ≈ 0.40 m/s (eq. 3.3.1: v_des = 25.13 s⁻¹
#          × r = 0.0159 m) = 25 s, +20 % → in by ≈ 52 s.
name: default
description: "One trial at 40 % of a 140 N baseline (56 N, Table 3.3) by a healthy walker over the 10 m walkway (section 3.4): start, stop after the walk, detach, reel, end when the cable is in."
seed: 1
end_time_s: 55

script:
  - {t_s: 1.0,  command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 19.0, command: stop}
  - {t_s: 22.0, command: reel}
