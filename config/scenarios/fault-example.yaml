# Fault injection on one 40 %-BL trial (56 N, §3.4.1 / Table 3.3) by the
# default healthy walker (start 1.0 s; walking 1.5 s to ≈ 13.5 s and detached
# at ≈ 15.5 s, measured with plant + control core; stride ≈ 1.09 s).
#   4.0 s  radio_burst 0.8 s: no foot-switch frames at all. Longer than the
#          ≈ 0.65 s between resisted single-limb stances (stride 1.09 s, single
#          stance ≈ 40 %, NOTES "Gait"), so it surely overlaps resistance, and
#          longer than the Resisting Timer (0.1 s, core params): resistance must
#          release smoothly and never resume on stale data (DESIGN §9.4).
#   5.0 s  switch_stuck_on, resisted M1 (bit 0) for 1.0 s.
#   6.5 s  switch_dead, unresisted heel switches (bits 10, 11) for 1.0 s.
#   8.0 s  encoder_glitch +400 counts (0.1 rev) once, in the unwinding
#          direction (a reel-direction jump could itself look like runaway).
#  19.0 s  stop (after the walk, as in default.yaml); the walker has detached.
#  21.0 s  motor_runaway −3.0 A (reel direction) until the end: the free
#          spool reels unexpectedly (−3 A × 0.076 N·m/A = −0.228 N·m against
#          0.11 + 0.021 N·m friction, §3.3.2/§2.3.2) → Motor Error (§3.3.4),
#          which is latched.
#  24.0 s  reel: must be rejected (Motor Error latched, DESIGN §9.2).
name: fault-example
description: "40 % BL trial with a radio burst during resistance, stuck and dead switches, an encoder glitch and a motor runaway that must end in Motor Error"
seed: 7
end_time_s: 28

rig:
  kind: gpt

faults:
  - {t_s: 4.0,  duration_s: 0.8, kind: radio_burst}
  - {t_s: 5.0,  duration_s: 1.0, kind: switch_stuck_on, mask: 0x001}
  - {t_s: 6.5,  duration_s: 1.0, kind: switch_dead, mask: 0xC00}
  - {t_s: 8.0,  kind: encoder_glitch, value: 400}
  - {t_s: 21.0, duration_s: 0, kind: motor_runaway, value: -3.0}

script:
  - {t_s: 1.0,  command: start, subject: 0, percent_bl: 40, baseline_N: 140}
  - {t_s: 19.0, command: stop}
  - {t_s: 24.0, command: reel, expect: rejected}   # Motor Error is absorbing (Fig. 3.6)
