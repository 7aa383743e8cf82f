# gptd parameters for the seed's rig as the thesis ran it (§3.3, §3.4.1):
# config/gpt.yaml with the safety additions of DESIGN §9.7–§9.9 set to the
# seed's behaviour, for research that must reproduce Fig. 3.6 exactly (the
# §3.4.1 verification, Tables 3.2/3.3). NOT for people: with these values
# the brake is held on a person who stops with the resisted foot down, a
# stuck heel switch resists the lifted foot, Stop drops the brake in one
# tick and the first step gets the full force (docs/control-core.md).
# Every other value equals config/gpt.yaml. Validate with:
#   gptd --check-config --config config/gpt-seed.yaml
profile: gpt                    # gpt (chapter 3) | force_display (chapter 2)
control_rate_Hz: 1000.0         # DESIGN §3: fixed-rate loop, 1 kHz

spool:
  radius_m: 0.0159              # §3.3.2: 3D-printed spool, diameter 3.18 cm
  encoder_counts_per_rev: 4000  # §2.2.1: quadrature encoder on the motor

brake:
  model: gpt_power              # eq. 3.3.2 (force display: force_display_hysteresis, eqs. 2.3.1/2.3.2)
  # eq. 3.3.2: i = c0 + c1 τ^1/2 + c2 τ^1/3 + c3 τ^1/4  (A, τ in N·m), floored at 0 A
  gpt: {c0_A: -0.05951, c1_A: 0.01538, c2_A: 0.2644, c3_A: -0.09759}
  # eq. 2.3.1 (rising current) and eq. 2.3.2 (falling current), B28D37H38
  rising: {c0_A: -0.8713, c1_A: 2.844, c2_A: -10.48, c3_A: 8.651}
  falling: {c0_A: -0.5317, c1_A: 2.004, c2_A: -6.792, c3_A: 5.458}
  max_torque_Nm: 6.78           # §3.3.2: S90MPA-B45D75S maximum output torque
  max_current_A: 0.5            # coil current command clamp (eq. 3.3.2 gives 0.32 A at 6.78 N·m)
  ramp_time_s: 0.06             # §3.3.3, Fig. 3.4: t_r, linear ramp from 0 A
  lock_torque_Nm: 6.78          # §3.3.4 Motor Error: "high magnitude torque" to block the shaft
  rate_limit_A_s: 1000.0        # safety stage slew limit on rising |i| (ours, not the seed's)
  compensate_walking_angle: false  # §3.7: divide the torque by cos α when α is known
  release_time_s: 0.0           # seed: Stop drops the brake at once
  dead_zone_current_A: 0.016    # eq. 3.3.2 at τ_0 = 0.11 N·m: a Start below 6.91 N (≈ τ_0 / r) is warned

motor:
  kt_Nm_A: 0.08                 # eq. 3.3.1: k_t used by the controller (§2.3.2 measured 0.076)
  max_current_A: 3.94           # §2.5.1: DCM50207 continuous current
  continuous_torque_Nm: 0.35    # Table 2.1: DCM50207 maximum continuous torque (motor alone: 27.56 N at 1.27 cm, §2.5.1)
  friction_comp_Nm: 0.06        # §3.3.3: forward friction compensation (≈54 % of 0.11 N·m)
  reel_tau0_Nm: 0.14            # eq. 3.3.1 τ_m0; seed prints 0.12 — see docs/control-core.md
  reel_gain_Nms: 0.000127       # eq. 3.3.1: K
  reel_speed_rad_s: 25.13       # eq. 3.3.1: v_des (4 rev/s, ≈0.4 m/s of cable)
  rate_limit_A_s: 2000.0        # safety stage slew limit on rising |i| (ours)

gait:
  link_timeout_s: 0.1           # radio frame older than this = link lost (frames at 100 Hz, §3.3.1)
  check_plausibility: false    # seed: Ron = any resisted switch on (Fig. 3.6 caption)
  plausible_strides: 2          # resisted strides without a violation before resistance resumes
  dead_switch_strides: 2        # a switch that worked, then unchanged over 2 strides of its own foot: dead (0 = off)

supervisor:
  resisting_timer_s: 0.1        # Fig. 3.6 Resisting Timer delay (not printed in the seed; see params.hpp)
  motor_error_speed_rad_s: 3.0  # §3.3.4 Motor Error: reel-direction speed no state commanded ...
  motor_error_window_s: 0.02    # ... sustained this long
  reel_overspeed_rad_s: 60.0    # runaway while reeling: faster than this
  reel_coast_s: 0.3             # after a reel the unpowered spool may coast down, never speed up
  reel_done_angle_rad: 0.5      # §3.3.4 Reeling ends when the cable is back (angle since Start)
  reel_timeout_s: 60.0          # Reeling gives up after this long
  max_force_N: 140.0            # cable force command limit (100 % of the 140 N baseline, §3.4.1)
  max_tick_gap_s: 0.05          # a control period longer than this: outputs off, fault (DESIGN §9.6)
  gentle_start_steps: 1         # seed: full force from the first resisted step (§3.3.4)
  stance_bound_factor: 1.5      # Resisting released when a phase lasts 1.5 × the person's median (DESIGN §9.7) ...
  single_stance_cap_s: 3600.0   # seed: no bound on the resisted stance
  double_support_min_s: 3600.0 # seed: no bound on double support ...
  double_support_cap_s: 3600.0  # ... (Fig. 3.6 has no exit from Resisting in double support)
  tether_check: false           # seed: the operator judges when to reel (§3.3.4)
  tether_tension_N: 2.0         # Reel refused while the load cell reads more (a free cable end reads ~0 N)
  tether_speed_rad_s: 1.0       # ... or while the shaft unwinds faster than this (someone pulls the cable out)
  reel_max_tension_N: 3.0       # a reel stops above this tension (a free cable end: ≈ 0 N; a stalled reel on a standing person: ≈ 5 N)
  tether_window_s: 0.05         # ... or when the shaft unwinds against it, for this long
  reel_stall_speed_rad_s: 2.0   # Reeling stops when the cable comes in slower than this ...
  reel_stall_s: 0.3             # ... for this long (v_des = 25.13 rad/s is reached within ≈ 0.1 s)
  load_cell_timeout_s: 0.1      # load-cell samples (62.5 Hz, §2.2.2) older than this are not used
  free_pull_N: 0.0               # off: the seed has no free-phase pull check (§3.3.4)
  free_pull_window_s: 0.1       # ... held this long ...
  free_pull_settle_s: 0.3       # ... once the brake command has been 0 A this long (field decay, §3.3.3)

force_display:
  actuators: both               # Fig. 2.3c: both actuators on the shaft (brake_only / motor_only: one off it)
  reel_threshold_rad: 3.0       # eq. 2.4.1: δ_th
  free_space_comp_Nm: 0.023     # §2.5.1: ≈45 % of the 0.051 N·m combined friction
  sonar_timeout_s: 0.2          # sonar runs at 25 Hz (§2.2.2)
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

calibration:                    # the brake calibration run of §2.3.1 (Fig. 3.3; docs/analysis.md)
  enabled: false                # true: Start runs the current schedule below instead of a walking trial
  start_current_A: 0.02         # first level (above eq. 3.3.2's 0.016 A dead zone)
  max_current_A: 0.15           # top level (eq. 3.3.2: 0.1445 A at 84 N, Table 3.3's top force)
  steps: 8                      # levels rising (the falling branch has one fewer), evenly spaced
  dwell_s: 2.0                  # time at each level; the fit uses the part after the brake's field lag

daemon:
  rt_priority: 80               # SCHED_FIFO priority of the control thread only
  lock_memory: true             # mlockall(MCL_CURRENT | MCL_FUTURE)
  cpu: -1                       # pin the control thread to this CPU (-1: no pinning)
  telemetry_rate_Hz: 100.0      # telemetry decimation
  stats_window_s: 1.0           # loop statistics window
  backend: sim                  # sim (hardware backends arrive with the drivers issue)
  record_dir: ""                # default recording directory ("" = only with --record)
