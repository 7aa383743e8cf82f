# The chapter-2 hybrid force display (§2.5.2): a virtual spring
# F = k·(x − x0)+ with k = 40 N/m, x = θ·r and x0 = 0 at Start (control
# core, docs/control-core.md). The hand moves 1.5 m away at 0.3 m/s, so the
# displayed force rises to ≈ 60 N at the far end; back toward the base the
# brake is off and the motor reels only while δ = θ − x/r > 3 rad (eq. 2.4.1).
# Run it with the force-display configuration:
#   gptd --sim --fast --no-dds --config config/force-display.yaml \
#        --scenario config/scenarios/force-display-spring.yaml
# Timing as force-display-constant.yaml: 11 s per move, Stop 13 s after Start.
name: force-display-spring
description: "Chapter-2 force display: hand-held user, virtual spring k = 40 N/m (section 2.5.2), two away/back moves at 0.3 m/s"
seed: 252
end_time_s: 30

rig:
  kind: force_display
  spool_radius_m: 0.0127        # §2.2.1: r = 1.27 cm
  inertia_kgm2: 0.0000803       # Table 2.1: hybrid device
  brake_friction_Nm: 0.034      # §2.2.1: B28D37H38 inherent friction
  brake_max_torque_Nm: 1.69     # §2.2.1: B28D37H38 rated maximum

walk:
  kind: hand
  start_x_m: 0.0                # at the base
  hand_speed_m_s: 0.3           # §2.5.1: slow move ≈ 0.3 m/s
  hand_travel_m: 1.5
  hand_pause_s: 1.0

script:
  - {t_s: 1,  command: start, subject: 0, force_N: 0, haptic: spring, stiffness_N_m: 40}
  - {t_s: 14, command: stop}
  - {t_s: 15, command: start, subject: 0, force_N: 0, haptic: spring, stiffness_N_m: 40}
  - {t_s: 28, command: stop}
