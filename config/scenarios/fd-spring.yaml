# §2.5.2, Fig. 2.8a/b: a strong virtual spring F = k·(x − x0)+, k = 60 N/m
# (x = θ·r, x0 at Start; control core): ≈ 90 N at the far end of the
# 1.5 m move. Force against position is a line of slope k while the user
# moves away; the vertical lines are the stops (the brake controls the force
# only while the user moves away).
# Run it with the matching configuration:
#   gptd --sim --fast --no-dds --config config/force-display.yaml \
#        --scenario config/scenarios/fd-spring.yaml --record DIR
# Timing: the hand (walk.kind: hand) moves 1.5 m away at 0.3 m/s, pauses 1 s and comes
# back: 11 s per move from its Start; Stop 2 s after the hand is back.
name: fd-spring
description: "Chapter-2 force display, combined device (Fig. 2.8a): virtual spring k = 60 N/m, three away/back moves at 0.3 m/s"
seed: 267
end_time_s: 43

rig:
  kind: force_display
  spool_radius_m: 0.0127        # §2.2.1: r = 1.27 cm
  inertia_kgm2: 0.0000803       # Table 2.1: hybrid device (motor + B28 rotor + coupler + spool)
  brake_friction_Nm: 0.034      # §2.2.1: B28D37H38 inherent friction
  brake_max_torque_Nm: 1.69     # §2.2.1: B28D37H38 rated maximum
  shaft: both                   # Fig. 2.3b: motor and brake on the shaft, no bearing

walk:
  kind: hand
  start_x_m: 0.0                # the hand at the base
  hand_speed_m_s: 0.3
  hand_travel_m: 1.5
  hand_pause_s: 1.0

script:
  - {t_s: 1, command: start, subject: 0, force_N: 0, haptic: spring, stiffness_N_m: 60}
  - {t_s: 14, command: stop}
  - {t_s: 15, command: start, subject: 0, force_N: 0, haptic: spring, stiffness_N_m: 60}
  - {t_s: 28, command: stop}
  - {t_s: 29, command: start, subject: 0, force_N: 0, haptic: spring, stiffness_N_m: 60}
  - {t_s: 42, command: stop}
