# §2.5.2, Fig. 2.8c/d: a strong virtual damper F = c·v+, c = 200 N·s/m
# (v = ω·r from the encoder, low-passed over force_display.damper_filter_s):
# 40, 70 and 100 N at the three moves' 0.2, 0.35 and 0.5 m/s. The brake follows eq. 2.3.1
# while the shaft accelerates and eq. 2.3.2 while it decelerates. Force
# against velocity is a line of slope c; it is noisier than the spring's
# force against position because the velocity is a difference of encoder
# counts.
# Run it with the matching configuration:
#   gptd --sim --fast --no-dds --config config/force-display.yaml \
#        --scenario config/scenarios/fd-damper.yaml --record DIR
# Timing: the hand (walk.kind: hand) moves 1.5 m away, pauses 1 s and comes
# back, each move faster (hand_speed_step_m_s): 16, 9.6 and 7 s from its
# Start; Stop 2 s (or a little more) after the hand is back.
name: fd-damper
description: "Chapter-2 force display, combined device (Fig. 2.8c): virtual damper c = 200 N s/m, three away/back moves at 0.2, 0.35 and 0.5 m/s"
seed: 268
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
  hand_speed_m_s: 0.2
  hand_speed_step_m_s: 0.15     # moves at 0.2, 0.35, 0.5 m/s: force against speed has a range
  hand_travel_m: 1.5
  hand_pause_s: 1.0

script:
  - {t_s: 1, command: start, subject: 0, force_N: 0, haptic: damper, damping_Ns_m: 200}
  - {t_s: 19, command: stop}
  - {t_s: 20, command: start, subject: 0, force_N: 0, haptic: damper, damping_Ns_m: 200}
  - {t_s: 32, command: stop}
  - {t_s: 33, command: start, subject: 0, force_N: 0, haptic: damper, damping_Ns_m: 200}
  - {t_s: 42, command: stop}
