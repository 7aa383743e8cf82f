# §2.5.1, Fig. 2.6d: as fd-free-space-combined-slow with fast moves,
# 0.6 m/s (twice the slow speed; the thesis gives no number). At 1.0 m/s the
# display reel (eq. 2.3.4 towards the 25 Hz sonar's x/r, §2.4.2) overshoots
# to ≈ 117 rad/s when the hand turns back, past the 100 rad/s reel
# overspeed bound, and the daemon latches Motor Error.
# Run it with the matching configuration:
#   gptd --sim --fast --no-dds --config config/force-display.yaml \
#        --scenario config/scenarios/fd-free-space-combined-fast.yaml --record DIR
# Timing: the hand (walk.kind: hand) moves 1.5 m away at 0.6 m/s, pauses 1 s and comes
# back: 6 s per move from its Start; Stop 2 s after the hand is back.
name: fd-free-space-combined-fast
description: "Chapter-2 force display, combined device (Fig. 2.6d): free space, three away/back moves at 0.6 m/s"
seed: 264
end_time_s: 28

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
  hand_speed_m_s: 0.6
  hand_travel_m: 1.5
  hand_pause_s: 1.0

script:
  - {t_s: 1, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 9, command: stop}
  - {t_s: 10, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 18, command: stop}
  - {t_s: 19, command: start, subject: 0, force_N: 0, haptic: free_space}
  - {t_s: 27, command: stop}
