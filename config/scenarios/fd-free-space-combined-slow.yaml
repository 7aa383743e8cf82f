# §2.5.1, Fig. 2.6c: the hybrid device (motor and brake on the shaft)
# displaying free space with slow moves: the motor cancels ≈ 45 % of the
# combined friction (average ≈ 2 N felt) and reels the slack in without
# force spikes.
# Run it with the matching configuration:
#   gptd --sim --fast --no-dds --config config/force-display.yaml \
#        --scenario config/scenarios/fd-free-space-combined-slow.yaml --record DIR
# Timing: the hand (walk.kind: hand) moves 1.5 m away at 0.3 m/s, pauses 1 s and comes
# back: 11 s per move from its Start; Stop 2 s after the hand is back.
name: fd-free-space-combined-slow
description: "Chapter-2 force display, combined device (Fig. 2.6c): free space, three away/back moves at 0.3 m/s"
seed: 263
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
  - {t_s: 1, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 14, command: stop}
  - {t_s: 15, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 28, command: stop}
  - {t_s: 29, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 42, command: stop}
