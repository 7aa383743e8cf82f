# gptd device profile and controller parameters — the chapter-2 hybrid force display.
#
# Every value here but one equals the daemon's embedded force-display default
# (core::force_display_defaults(), applied by `profile: force_display`):
# supervisor.reel_overspeed_rad_s is raised from 60 to 100 rad/s (see there).
# Delete any other line below `profile` and nothing changes. Sections and equations refer to the thesis (chapter 2;
# chapter-3 values that this profile keeps are marked). Units are SI and are
# part of every key name. Validate with: gptd --check-config config/force-display.yaml
# Run it only with a scenario whose rig.kind is force_display (gptd refuses a
# mismatch), e.g. config/scenarios/force-display-constant.yaml.
profile: force_display          # chapter 2: hybrid haptic force display (Start runs a haptic element, §2.5)
control_rate_Hz: 1000.0         # DESIGN §3: fixed-rate loop, 1 kHz

spool:
  radius_m: 0.0127              # §2.2.1: force-display spool r = 1.27 cm
  encoder_counts_per_rev: 4000  # §2.2.1: quadrature encoder on the motor

brake:
  model: force_display_hysteresis  # eqs. 2.3.1 (rising current) / 2.3.2 (falling current), B28D37H38
  # eq. 3.3.2 (GPT brake; not used by this model, kept for completeness)
  gpt: {c0_A: -0.05951, c1_A: 0.01538, c2_A: 0.2644, c3_A: -0.09759}
  # eq. 2.3.1 (rising current) and eq. 2.3.2 (falling current): i = c0 + c1 τ^1/2 + c2 τ^1/3 + c3 τ^1/4
  rising: {c0_A: -0.8713, c1_A: 2.844, c2_A: -10.48, c3_A: 8.651}
  falling: {c0_A: -0.5317, c1_A: 2.004, c2_A: -6.792, c3_A: 5.458}
  max_torque_Nm: 1.69           # §2.2.1: B28D37H38 rated maximum
  max_current_A: 0.5            # coil current command clamp (same as the GPT default)
  ramp_time_s: 0.0              # chapter 2 applies the brake directly (no Fig. 3.4 ramp)
  lock_torque_Nm: 1.69          # Motor Error lock at the rated maximum
  rate_limit_A_s: 1000.0        # safety stage slew limit on rising |i| (ours, not the seed's)
  compensate_walking_angle: false  # §3.7 (GPT only)
  release_time_s: 0.2           # GPT releases other than toe-off (DESIGN §9.8); the force display's Stop is immediate
  dead_zone_current_A: 0.0      # eq. 2.3.1 is 0 A up to ≈ 0.056 N·m: its zero is the smallest controllable force

motor:
  kt_Nm_A: 0.08                 # eq. 3.3.1: k_t used by the controller (§2.3.2 measured 0.076)
  max_current_A: 3.94           # §2.5.1: DCM50207 continuous current
  continuous_torque_Nm: 0.35    # Table 2.1: DCM50207 maximum continuous torque (motor alone: 27.56 N at 1.27 cm, §2.5.1)
  friction_comp_Nm: 0.023       # §2.5.1: ≈45 % of the 0.051 N·m combined friction
  reel_tau0_Nm: 0.14            # eq. 3.3.1 τ_m0 (GPT reel law and manual reel; the force display reels with eq. 2.3.4)
  reel_gain_Nms: 0.000127       # eq. 3.3.1: K (GPT reel law)
  reel_speed_rad_s: 25.13       # eq. 3.3.1: v_des (GPT reel law)
  rate_limit_A_s: 2000.0        # safety stage slew limit on rising |i| (ours)

gait:
  link_timeout_s: 0.1           # radio frame age limit (the force display ignores the gait)
  check_plausibility: true      # switch pattern vs gait: stuck/dead switch = fault, no resistance (DESIGN §9.9)
  plausible_strides: 2          # resisted strides without a violation before resistance resumes
  dead_switch_strides: 2        # a switch that worked, then unchanged over 2 strides of its own foot: dead (0 = off)

supervisor:
  resisting_timer_s: 0.1        # Fig. 3.6 Resisting Timer delay (GPT)
  motor_error_speed_rad_s: 3.0  # §3.3.4 Motor Error: reel-direction speed no state commanded ...
  motor_error_window_s: 0.02    # ... sustained this long
  reel_overspeed_rad_s: 100.0   # runaway while reeling: faster than this. NOT the default (60): the
                                # display reel tracks the hand (eq. 2.3.4 towards x/r), and §2.5.1's fast
                                # moves (≈1.0 m/s) need 1.0/0.0127 = 79 rad/s; with 60 the reel of a
                                # 0.3 m/s return already peaked at 62–65 rad/s and latched Motor Error
  reel_coast_s: 0.3             # after a reel the unpowered spool may coast down, never speed up
  reel_done_angle_rad: 0.5      # §3.3.4 Reeling ends when the cable is back (angle since Start)
  reel_timeout_s: 60.0          # Reeling gives up after this long
  max_force_N: 130.0            # §2.4.1: "cable tensions up to about 130 N" (130 N × 1.27 cm ≤ 1.69 N·m)
  max_tick_gap_s: 0.05          # a control period longer than this is a fault: outputs off, trial ends (DESIGN §9.6)
  gentle_start_steps: 3         # k-th resisted step of a trial gets k/3 of the force (1 = the seed, §3.3.4)
  stance_bound_factor: 1.5      # Resisting released when a phase lasts 1.5 × the person's median (DESIGN §9.7) ...
  single_stance_cap_s: 1.0      # ... single stance: never longer than this (and this until 3 are known)
  double_support_min_s: 0.15    # ... double support: at least this (switches see 0–0.1 s while walking) ...
  double_support_cap_s: 0.5     # ... and at most this: the person stopped with both feet down
  tether_check: true            # GPT profile only (DESIGN §9.10)
  tether_tension_N: 2.0         # Reel refused while the load cell reads more (a free cable end reads ~0 N)
  tether_speed_rad_s: 1.0       # ... or while the shaft unwinds faster than this (someone pulls the cable out)
  reel_max_tension_N: 3.0       # a reel stops above this tension (a free cable end: ≈ 0 N; a stalled reel on a standing person: ≈ 5 N)
  tether_window_s: 0.05         # ... or when the shaft unwinds against it, for this long
  reel_stall_speed_rad_s: 2.0   # Reeling stops when the cable comes in slower than this ...
  reel_stall_s: 0.3             # ... for this long (v_des = 25.13 rad/s is reached within ≈ 0.1 s)
  load_cell_timeout_s: 0.1      # load-cell samples (62.5 Hz, §2.2.2) older than this are not used
  free_pull_N: 14.0              # a pull with the brake off (free phase) ends the trial; 0 = off
  free_pull_window_s: 0.1       # ... held this long ...
  free_pull_settle_s: 0.3       # ... once the brake command has been 0 A this long (field decay, §3.3.3)
  recoil_drop_N: 3.0            # Resisting: the load cell this far below its peak with the shaft standing
  recoil_speed_rad_s: 0.5       # ... (slower than this) = the held cable pulls the person back: release; 0 N = off
  recoil_still_rise_N: 0.0      # ... or the person stopped against the brake: the load cell rose less than this ...
  recoil_still_s: 0.04          # ... within this, the shaft slower than ...
  recoil_still_speed_rad_s: 4.0 # ... this (6 cm/s of cable), reading at least ...
  recoil_still_min_N: 10.0      # ... this: release before the cable pulls them back; 0 N = off (docs/safety.md: the cost)
  recoil_release_time_s: -1.0   # a recoil releases over this (-1: brake.release_time_s)

force_display:
  actuators: both               # Fig. 2.3c: both actuators on the shaft (brake_only / motor_only: one off it)
  reel_threshold_rad: 3.0       # eq. 2.4.1: δ_th, reel only when δ = θ − x/r exceeds it
  free_space_comp_Nm: 0.023     # §2.5.1: ≈45 % of the 0.051 N·m combined friction
  sonar_timeout_s: 0.2          # sonar runs at 25 Hz (§2.2.2); older ⇒ no reel, fault
  damper_filter_s: 0.1          # §2.5.2 virtual damper: low-pass of the cable speed it uses (ours)
  reel_kp_1_s2: 400.0           # eq. 2.3.4: K_p of the reel PD
  reel_kd_1_s: 40.0             # eq. 2.3.4: K_d
  inertia_kgm2: 0.0000803       # Table 2.1: hybrid device inertia
  damping_Nms: 0.0000745        # Table 2.1
  friction_Nm: 0.051            # Table 2.1: hybrid device minimum friction

ident:                          # adaptive identification, eqs. 2.3.3–2.3.6 (§2.3.2)
  amplitude_rad: 25.0           # eq. 2.3.6: θ_des = 25 sin t + 25 sin √2 t
  kp_1_s2: 100.0                # eq. 2.3.4: K_p
  kd_1_s: 20.0                  # eq. 2.3.4: K_d
  friction_Nm: 0.021            # §2.3.2: τ_f
  gamma_J: 0.000000001          # adaptation gain for Ĵ (eq. 2.3.5, P scaling)
  gamma_b: 0.00000001           # adaptation gain for b̂
  J0_kgm2: 0.00003              # initial estimate of J
  b0_Nms: 0.00003               # initial estimate of b

daemon:
  rt_priority: 80               # SCHED_FIFO priority of the control thread only
  lock_memory: true             # mlockall(MCL_CURRENT | MCL_FUTURE)
  cpu: -1                       # pin the control thread to this CPU (-1: no pinning)
  telemetry_rate_Hz: 100.0      # telemetry decimation
  stats_window_s: 1.0           # loop statistics window
  backend: sim                  # sim: the virtual plant (with --sim); rig: the devices: section (docs/devices.md)
  record_dir: ""                # default recording directory ("" = only with --record)
  record_min_free_min: 10.0     # start-up refuses a recording directory without room for this many minutes
