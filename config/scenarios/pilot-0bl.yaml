# Pilot study of §3.4.2 (thesis chapter 3, Table 3.1), condition 0 % BL:
# one participant wearing the GPT harness walks the 10 m over-ground walkway
# with resistance during single-limb stance of the resisted leg. Baseline
# (BL) = the participant's own average peak propulsion, 133.3 N (§3.4.2,
# Fig. 3.8); 0 % BL = 0.0 N intended. Five trials (Table 3.1 lists 5–7 per
# condition). Analyse with gpt-analyze (docs/analysis.md): peaks, impulses,
# θ (eq. 3.4.1) from the truth AP-GRF columns, as Figs. 3.11–3.13.
#
# The simulated participant (docs/plant.md §Walker): 68 kg (133.3 N is
# 0.20 body weight, the walker's push-off scale), 1.2 m/s, 110 steps/min,
# near-symmetric with the resisted leg slightly stronger (propulsion share
# 0.49 on the other leg: the participant "started with slightly asymmetric
# impulses in the baseline", §3.5.2).
#
# Trial timing as the verification scenarios (trial k = 0..4 starts at
# T0 = 1 + 60 k s): stop T0+20, reel T0+25, next start T0+60; the walk ends
# by T0+14 s and the walker is back and the cable in before the next Start
# (tests/integration/plant ShippedScripts.FitTheWalker checks it).

name: pilot-0bl
description: "Pilot study (section 3.4.2, Table 3.1): 0 % of a 133.3 N baseline (0.0 N), five trials over the 10 m walkway"
seed: 3500
end_time_s: 300

rig:
  kind: gpt

subject:
  mass_kg: 68.0
  speed_m_s: 1.2
  cadence_steps_min: 110
  stance_fraction: 0.60
  paretic_propulsion_share: 0.49   # the unresisted leg's share: slightly weaker
  paretic_stance_scale: 1.0
  paretic_is_resisted: false
  walking_angle_rad: 0.0
  reaction_time_s: 0.5

walk:
  kind: walker
  start_x_m: 0.5
  distance_m: 10.0
  detach_delay_s: 2.0
  return_speed_m_s: 1.0

sensors: {}

faults: []

script:
  # trial 1
  - {t_s: 1, command: start, subject: 0, percent_bl: 0, baseline_N: 133.3}
  - {t_s: 21, command: stop}
  - {t_s: 26, command: reel}
  # trial 2
  - {t_s: 61, command: start, subject: 0, percent_bl: 0, baseline_N: 133.3}
  - {t_s: 81, command: stop}
  - {t_s: 86, command: reel}
  # trial 3
  - {t_s: 121, command: start, subject: 0, percent_bl: 0, baseline_N: 133.3}
  - {t_s: 141, command: stop}
  - {t_s: 146, command: reel}
  # trial 4
  - {t_s: 181, command: start, subject: 0, percent_bl: 0, baseline_N: 133.3}
  - {t_s: 201, command: stop}
  - {t_s: 206, command: reel}
  # trial 5
  - {t_s: 241, command: start, subject: 0, percent_bl: 0, baseline_N: 133.3}
  - {t_s: 261, command: stop}
  - {t_s: 266, command: reel}
