# §2.5.1, Fig. 2.6a: the force display with only the brake on the shaft
# (Fig. 2.3c), displaying free space. The brake is "not activated at all";
# the user feels its inherent friction and the support bearing's (≈ 4 N)
# while moving away, and the brake "does not have the ability to gather
# unwound cable when the user moves back toward the base": no reeling.
# Run it with the matching configuration:
#   gptd --sim --fast --no-dds --config config/force-display-brake-only.yaml \
#        --scenario config/scenarios/fd-free-space-brake-only.yaml --record DIR
# Timing: the hand (walk.kind: hand) moves 1.5 m away at 0.3 m/s, pauses 1 s and comes
# back: 11 s per move from its Start; Stop 2 s after the hand is back.
name: fd-free-space-brake-only
description: "Chapter-2 force display, brake only (Fig. 2.6a): free space, three away/back moves at 0.3 m/s"
seed: 261
end_time_s: 43

rig:
  kind: force_display
  spool_radius_m: 0.0127        # §2.2.1: r = 1.27 cm
  inertia_kgm2: 0.0000243       # Table 2.1: hybrid 8.03e-5 less the motor (5.60e-5, §2.3.2)
  brake_friction_Nm: 0.034      # §2.2.1: B28D37H38 inherent friction
  brake_max_torque_Nm: 1.69     # §2.2.1: B28D37H38 rated maximum
  shaft: brake_only           # Fig. 2.3c: the motor is off the shaft, a bearing supports it
  bearing_friction_Nm: 0.017    # §2.5.1: brake alone ≈ 4 N = (0.034 + 0.017) N·m / 0.0127 m

walk:
  kind: hand
  start_x_m: 0.0                # the hand at the base
  hand_speed_m_s: 0.3
  hand_travel_m: 1.5
  hand_pause_s: 1.0

script:
  - {t_s: 1, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 14, command: stop}
  - {t_s: 15, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 28, command: stop}
  - {t_s: 29, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 42, command: stop}
