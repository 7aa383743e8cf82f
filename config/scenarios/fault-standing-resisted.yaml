# The person stops walking with the resisted foot down (DESIGN §9.7).
# The first two trials of verification-20bl.yaml (same seed, so the same
# walk): at the end of the second walkway the resisted foot is the last one
# down, and Fig. 3.6 has no exit from Resisting in double support. With the
# seed's core the brake (28 N set, 37 N true tension) stayed on for the whole
# 2 s of standing before the harness came off, and on until Stop at 81 s. The
# core must release it within the double-support bound.
# Timing as verification-20bl.yaml (trial k at 1 + 60 k s; stop +20 s, reel +25 s);
# end_time_s: last reel at 86 s + 34 s (10 m at 0.40 m/s + 20 %, then margin).

name: fault-standing-resisted
description: "Two trials of the 20 % BL verification walk; in the second the resisted foot is the last one down and the person stands with the brake on"
seed: 3420              # any fixed value: the run is deterministic
end_time_s: 120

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
  - {t_s: 1, command: start, subject: 0, percent_bl: 20, baseline_N: 140}   # 20 % of 140 N (§3.4.1)
  - {t_s: 21, command: stop}
  - {t_s: 26, command: reel}
  # trial 2
  - {t_s: 61, command: start, subject: 0, percent_bl: 20, baseline_N: 140}   # 20 % of 140 N (§3.4.1)
  - {t_s: 81, command: stop}
  - {t_s: 86, command: reel}
