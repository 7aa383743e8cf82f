# A person with moderate hemiparesis after stroke, paretic leg resisted
# (the intended use, §3.6: "applying GPT resistance during paretic leg
# stance phase would lead to increased paretic side propulsion").
# Severity "moderate" after Bowden et al., Stroke 2006;37:872: paretic share
# of total propulsion 0.36 (NOTES "Physics"); slower walking, 0.5 m/s
# (treadmill studies used 0.4–0.6 m/s, NOTES). Two trials.
#
# Trial timing (starts at T0 = 1 s and 96 s). Nominal walk: reaction 1.0 s
# + 10 m / 0.5 m/s = 21 s; the plant's walker was measured to reach the end
# at T0 + 30.3–31.0 s (speed sag against the resistance: ≈ 0.37 m/s; plant +
# control core, 2026-12-12, after the walker's regulator change; 43.4 s
# before), so the script allows ≈ 2.4 × the nominal walk:
#   stop   T0+50       after the measured walk end, ≥ 1.0 + 2 × 20 s
#   detach walk end + walk.detach_delay_s (5 s): ≈ T0+36.0 measured
#   reel   T0+58       ≤ 10 m at ≈ 0.40 m/s (eq. 3.3.1: 25.13 s⁻¹ × 0.0159 m) = 25 s, +20 % → in by T0+88
#   back   ≤ T0+75     10 m at 0.5 m/s after detaching (stop + detach + 20 s)
#   next   T0+95       after the cable is in and the walker is back
# end_time_s: last reel at 154 s + 30 s = 184 s, end at 190 s.
name: hemiparetic-example
description: "Moderate hemiparesis (Bowden 2006: paretic propulsion share 0.36), 0.5 m/s, paretic leg resisted at 20 % of 140 N (28 N), two trials"
seed: 2006
end_time_s: 190

rig:
  kind: gpt

subject:
  mass_kg: 75.0                    # assumed (not in the seed)
  speed_m_s: 0.5                   # NOTES: 0.4–0.6 m/s in hemiparetic treadmill studies
  cadence_steps_min: 75            # ≈ 0.40 m steps at 0.5 m/s (estimate; slower than healthy 110)
  stance_fraction: 0.65            # longer stance / double support than healthy 0.60 (estimate)
  paretic_propulsion_share: 0.36   # Bowden et al. 2006, moderate severity
  paretic_stance_scale: 0.85       # shorter paretic single-limb stance (estimate)
  paretic_is_resisted: true        # resist the paretic leg (§3.6)
  walking_angle_rad: 0.0
  reaction_time_s: 1.0             # slower to get going (estimate)
  stride_variability: 0.04         # more variable than healthy 0.02 (estimate)
  regulator_gain: 0.5              # SubjectParams default; 0.3 (the earlier estimate) let the ~4.9 N residual drag hold the subject at 0.43 m/s
  max_propulsion_scale: 1.5        # less propulsive reserve (estimate)

walk:
  kind: walker
  start_x_m: 0.5
  distance_m: 10.0                 # the 10 m walkway (§3.4)
  detach_delay_s: 5.0              # therapist unhooks the harness (estimate)
  return_speed_m_s: 0.5            # walks back at the same slow speed

sensors: {}                        # SensorParams defaults (Table 3.2 switch offsets, §3.3.1 radio)

faults: []

script:
  # The subject's own baseline would come from a pre-training condition
  # (Table 3.1); none is given for a stroke survivor, so this example uses
  # the verification test's 140 N baseline (§3.4.1) at a gentle 20 %.
  - {t_s: 1,   command: start, subject: 1, percent_bl: 20, baseline_N: 140}
  - {t_s: 51,  command: stop}
  - {t_s: 59,  command: reel}
  - {t_s: 96,  command: start, subject: 1, percent_bl: 20, baseline_N: 140}
  - {t_s: 146, command: stop}
  - {t_s: 154, command: reel}
