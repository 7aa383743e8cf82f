# Device verification test of §3.4.1 (thesis chapter 3): an experimenter
# (healthy, symmetric gait) wearing the GPT harness starts near the device
# and walks away to the end of the 10 m over-ground walkway; 140 N baseline
# (BL, "a typical peak propulsion force magnitude", §3.4.1); FIVE trials per
# condition (§3.4.1). Condition here: 30 % BL = 42 N intended
# (Table 3.3: measured 47.5 ± 3.7 N).
#
# Trial timing (trial k = 0..4 starts at T0 = 1 + 60 k s). Nominal walk:
# reaction 0.5 s + 10 m / 1.2 m/s = 8.8 s; the plant's walker (gait start,
# stopping steps, speed sag under resistance) needs more. Measured on this
# file (gptd --sim --fast --no-dds --scenario F --record DIR, 2026-12-16:
# detach = the harness coming off, true_tension_N 0 from then on in the
# trial CSV; walk end = detach − walk.detach_delay_s; the reel from Reeling
# to Idle in the log), over the five trials:
#   start  T0         operator presses Start (§3.3.4)
#   walk   ends T0+11.3–11.5 (the walker stands at the end of the walkway)
#   stop   T0+20      ≥ reaction + 2 × 10 m / 1.2 m/s = 17.2 s; 8.5–8.7 s after the walk end; the trial is saved at T0+20.0
#   detach walk end + walk.detach_delay_s (2 s): T0+13.3–13.5
#   reel   T0+25      11.5–11.7 s after the detach (§3.3.4: "After the user is detached ... 'Reel'")
#   reeled T0+50.9–51.2: the reel takes 25.9–26.2 s (10 m at v_des·r = 25.13 s⁻¹ × 0.0159 m ≈ 0.40 m/s, eq. 3.3.1, = 25 s)
#   back   about 10 s after the detach: the walker walks 10 m back at 1.0 m/s
#   next   T0+60      after the cable is in and the walker is back (tests/integration/plant
#                     ShippedScripts.FitTheWalker checks that Stop, Reel and the next Start fit the walker)
# end_time_s 300: the last reel (266 s) is done at 292.0 s.

name: verification-30bl
description: "Verification test (section 3.4.1): 30 % of a 140 N baseline (42 N), five trials over the 10 m walkway"
seed: 3430              # any fixed value: the run is deterministic
end_time_s: 300           # see the timing above

rig:
  kind: gpt               # the chapter-3 rig (§3.3.2); every other rig value = RigParams defaults

subject:                  # the experimenter: healthy, symmetric (§3.4.1); not characterised in the seed
  mass_kg: 70.0           # assumed adult body mass (not in the seed)
  speed_m_s: 1.2          # typical comfortable over-ground speed (not in the seed)
  cadence_steps_min: 110  # stride ≈ 1.09 s (NOTES "Gait": 1.0–1.1 s strides)
  stance_fraction: 0.60   # NOTES "Gait": stance ≈ 60 %
  paretic_propulsion_share: 0.5   # symmetric: no paretic leg
  paretic_stance_scale: 1.0
  walking_angle_rad: 0.0  # straight away from the device (§3.7)
  reaction_time_s: 0.5    # Start pressed → first step (estimate)

walk:
  kind: walker
  start_x_m: 0.5          # "started near the GPT" (§3.4.1)
  distance_m: 10.0        # 10 m over-ground walkway (§3.4)
  detach_delay_s: 2.0     # unhooking the harness (estimate)
  return_speed_m_s: 1.0   # walking back, cable detached (estimate)

sensors: {}               # SensorParams defaults: Table 3.2 switch offsets, 100 Hz XBee (§3.3.1)

faults: []

script:
  # trial 1
  - {t_s: 1, command: start, subject: 0, percent_bl: 30, baseline_N: 140}   # 30 % of 140 N (§3.4.1)
  - {t_s: 21, command: stop}
  - {t_s: 26, command: reel}
  # trial 2
  - {t_s: 61, command: start, subject: 0, percent_bl: 30, baseline_N: 140}   # 30 % of 140 N (§3.4.1)
  - {t_s: 81, command: stop}
  - {t_s: 86, command: reel}
  # trial 3
  - {t_s: 121, command: start, subject: 0, percent_bl: 30, baseline_N: 140}   # 30 % of 140 N (§3.4.1)
  - {t_s: 141, command: stop}
  - {t_s: 146, command: reel}
  # trial 4
  - {t_s: 181, command: start, subject: 0, percent_bl: 30, baseline_N: 140}   # 30 % of 140 N (§3.4.1)
  - {t_s: 201, command: stop}
  - {t_s: 206, command: reel}
  # trial 5
  - {t_s: 241, command: start, subject: 0, percent_bl: 30, baseline_N: 140}   # 30 % of 140 N (§3.4.1)
  - {t_s: 261, command: stop}
  - {t_s: 266, command: reel}
