# gptd configuration: the chapter-2 force display with only the brake on the
# shaft (Fig. 2.3c; §2.5.1 "when the system has only the brake"). Everything
# not named here is the force-display default (profile force_display,
# core::force_display_defaults(), config/force-display.yaml lists every key).
# The controller drives no motor current (no friction compensation, no reel)
# and refuses Reel and Manual Reel (reason: needs an actuator that is
# disconnected from the shaft). Run it with a scenario whose rig.shaft is
# brake_only, e.g. config/scenarios/fd-free-space-brake-only.yaml.
profile: force_display

force_display:
  actuators: brake_only         # Fig. 2.3c: the motor is off the shaft
