# The chapter-2 hybrid force display (§2.4, §2.5.1): a hand-held user pulls
# the cable away from the base and back while the daemon displays a constant
# force of 60 N (§2.5.1: "desired force 60 N"). Run it with the force-display
# configuration:
#   gptd --sim --fast --no-dds --config config/force-display.yaml \
#        --scenario config/scenarios/force-display-constant.yaml
# Away the brake holds 60 N (eq. 2.3.1, rising branch); back toward the base
# the brake is off and the motor reels only while δ = θ − x/r > 3 rad
# (eq. 2.4.1, §2.4.2).
#
# Timing. The hand (walk.kind: hand, 2 kg on a 3 Hz position servo, plant)
# moves away at 0.3 m/s for 1.5 m (5 s), pauses 1 s, comes back (5 s): 11 s
# per move from its Start. Each Start begins one move; Stop 13 s after it
# (2 s for the servo to settle); three moves:
#   start 1, 15, 29 s   stop 14, 28, 42 s   end 44 s.
name: force-display-constant
description: "Chapter-2 force display: hand-held user, constant force 60 N (section 2.5.1), three away/back moves at 0.3 m/s"
seed: 25
end_time_s: 44

rig:
  kind: force_display
  spool_radius_m: 0.0127        # §2.2.1: r = 1.27 cm
  inertia_kgm2: 0.0000803       # Table 2.1: hybrid device (motor + B28 rotor + spool)
  brake_friction_Nm: 0.034      # §2.2.1: B28D37H38 inherent friction
  brake_max_torque_Nm: 1.69     # §2.2.1: B28D37H38 rated maximum

walk:
  kind: hand
  start_x_m: 0.0                # hand at the base at rest (any start works: the core takes eq. 2.4.1's
                                # x from where the sonar read at Start, as θ is zeroed there; with
                                # 0.3 m the three moves give the same 59.1/58.6/57.3 N)
  hand_speed_m_s: 0.3           # §2.5.1: slow move ≈ 0.3 m/s
  hand_travel_m: 1.5
  hand_pause_s: 1.0

script:
  - {t_s: 1,  command: start, subject: 0, force_N: 60, haptic: constant_force}
  - {t_s: 14, command: stop}
  - {t_s: 15, command: start, subject: 0, force_N: 60, haptic: constant_force}
  - {t_s: 28, command: stop}
  - {t_s: 29, command: start, subject: 0, force_N: 60, haptic: constant_force}
  - {t_s: 42, command: stop}
