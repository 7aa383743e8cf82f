# gptd configuration: the chapter-2 force display with only the motor on the
# shaft (Fig. 2.3c; §2.5.1 "the motor can spool the cable"). Everything not
# named here is the force-display default (profile force_display,
# core::force_display_defaults(), config/force-display.yaml lists every key).
# The controller drives no brake current and displays free space only: a
# constant force above motor.continuous_torque_Nm / spool.radius_m
# (0.35 N·m / 1.27 cm = 27.56 N, §2.5.1) is refused as beyond what the motor
# alone can hold, and every other resisting element as needing the
# disconnected brake (the motor never resists, DESIGN §9.1). Run it with a
# scenario whose rig.shaft is motor_only, e.g.
# config/scenarios/fd-free-space-motor-only.yaml.
profile: force_display

supervisor:
  reel_overspeed_rad_s: 100.0   # as config/force-display.yaml: the display reel tracks the hand

force_display:
  actuators: motor_only         # Fig. 2.3c: the brake is off the shaft
  free_space_comp_Nm: 0.030     # ≈ 79 % of the motor's 0.021 N·m plus the bearing's 0.017 N·m (average < 1 N, §2.5.1)
