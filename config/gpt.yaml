# gptd device profile and controller parameters — the Gait Propulsion Trainer.
#
# Every value here equals the daemon's embedded default, so this file is a
# commented reference: delete any line and nothing changes. Sections and
# equations refer to the thesis (chapters 2 and 3). Units are SI and are part
# of every key name. Validate with: gptd --check-config --config FILE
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
  compensate_walking_angle: false  # §3.7: operator setting walking_angle_comp starts at 1 (torque F·r·cos α) when true
  release_time_s: 0.2           # Stop / fault / stance-bound releases fall to 0 A over this (DESIGN §9.8; 0 = the seed's Stop)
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
  check_plausibility: true      # switch pattern vs gait: stuck/dead switch = fault, no resistance (DESIGN §9.9)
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
  max_tick_gap_s: 0.05          # a control period longer than this is a fault: outputs off, trial ends (DESIGN §9.6)
  gentle_start_steps: 3         # k-th resisted step of a trial gets k/3 of the force (1 = the seed, §3.3.4)
  stance_bound_factor: 1.5      # Resisting released when a phase lasts 1.5 × the person's median (DESIGN §9.7) ...
  single_stance_cap_s: 1.0      # ... single stance: never longer than this (and this until 3 are known)
  double_support_min_s: 0.15    # ... double support: at least this (switches see 0–0.1 s while walking) ...
  double_support_cap_s: 0.5     # ... and at most this: the person stopped with both feet down
  tether_check: true            # no reel while the person is attached (DESIGN §9.10; false = the seed's reel, §3.3.4)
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

# Controller options beyond the seed (docs/control-core.md "Options beyond the
# seed"): all off here, so this file runs the seed's controllers of §3.3.3.
# config/gpt-plus.yaml switches every one on.
force_loop:
  enabled: false                # force on target: learned correction of eq. 3.3.2, shaped ramp, motor trim
  source: auto                  # auto | load_cell | estimate: where the loop reads the tension (§2.2.2)
  adapt_rate: 0.6               # share of the plateau's log error corrected after each resisted step
  correction_initial: 1.0       # the correction starts here (1 = eq. 3.3.2 as printed)
  correction_min: 0.4
  correction_max: 2.0
  plateau_ratio: 1.1            # plateau aimed at / set force (offsets the rise and fall of Table 3.3's segment mean)
  learn_aim: false              # true: learn that aim per force from each step's Table 3.3 segment mean (load cell)
  aim_rate: 0.3                 # share of a segment's log error the aim corrects per step
  segment_level_N: 4.5          # the segment: tension above this (Table 3.3 residual, Fig. 3.9)
  aim_min: 0.9                  # the learned aim stays within [aim_min, aim_max]
  aim_max: 1.3
  settle_s: 0.08                # plateau samples from this long after the ramp ends
  brake_lag_s: 0.06             # first-order current→torque lag of the brake (coil + field)
  shaped_lag_s: 0.02            # the lag the shaped ramp makes the torque follow
  boost_max: 1.6                # shaped command at most this × the target torque
  trim_gain_Nm_N: 0.008         # motor forward torque per N above the plateau (r = 0.0159 cancels all)
  trim_max_Nm: 0.25             # at most this (Table 2.1: 0.35 N·m continuous)
  trim_filter_s: 0.05           # the trim's low-pass on the tension (cable mode ≈ 14 Hz, load cell 62.5 Hz)
  active_damping_Nms: 0.012     # + this × (ω̄ − ω) forward while resisting (ω̄: drag_comp.speed_filter_s), within trim_max_Nm
  inertia_kgm2: 0.0001          # shaft model: spool, rotor, coupler, motor
  motor_friction_Nm: 0.021      # Table 2.1
  damping_Nms: 0.0000745        # Table 2.1

release_boost:
  torque_Nm: 0.0                # forward unwinding torque at the end of a resisted step (0 = the seed)
  reference_force_N: 0.0        # torque_Nm from this set force on, in proportion below it (0 = at every force)
  time_s: 0.04                  # for at most this long
  end_tension_N: 6.0            # the tension (load cell, else the shaft model) below this ends it
  overspeed_rad_s: 80.0         # so does unwinding this much faster than when the step ended (slack)

drag_comp:
  torque_Nm: 0.0                # friction compensation while paying out beyond §3.3.3's (0 = the seed)
  full_speed_rad_s: 10.0        # full from this unwinding speed, the seed's at standstill
  friction_Nm: 0.131            # brake τ_0 0.11 (§3.3.2) + motor 0.021 (Table 2.1): torque_Nm stays below
  min_tension_N: 1.0            # a fresh load cell below this backs the extra off
  damping_Nms: 0.012            # active damping of the spool-cable ringing: − this × (ω − ω̄)
  speed_filter_s: 0.01          # ω̄: the shaft speed low-passed over this

predict:
  enabled: false                # predictive gait timing: the brake acts ahead of Fig. 3.6's switching (false = the seed)
  history_strides: 4            # toe-off intervals averaged per side
  min_strides: 2                # intervals per side before a prediction is used (the first strides are reactive)
  max_sd_s: 0.04                # irregular gait: recent intervals with a larger standard deviation fall back to reactive
  lead_on_s: 0.05               # the onset ramp starts this long before the predicted Ron·URoff (Resisting)
  lead_off_s: 0.05              # the brake is released this long before the predicted resisted toe-off
  release_level_N: 4.5          # ... and earlier by the measured decay below this (Table 3.3 residual, load cell)
  decay_allowance_s: 0.03       #     beyond this decay time (the part lead_off_s covers)
  max_extra_lead_s: 0.0         #     by at most this (0 = the fixed lead_off_s; docs/control-core.md "Early release")
  cancel_tol_s: 0.06            # a predicted event this late is a miss: early ramp taken back (two in a row: history restarts)
  max_interval_s: 1.5           # a longer interval is a pause: history restarts
  max_frame_age_s: 0.03         # no early action while the newest radio frame is older than this

daemon:
  rt_priority: 80               # SCHED_FIFO priority of the control thread only
  lock_memory: true             # mlockall(MCL_CURRENT | MCL_FUTURE)
  cpu: -1                       # pin the control thread to this CPU (-1: no pinning)
  telemetry_rate_Hz: 100.0      # telemetry decimation
  stats_window_s: 1.0           # loop statistics window
  backend: sim                  # sim: the virtual plant (with --sim); rig: the devices: section (docs/devices.md)
  record_dir: ""                # default recording directory ("" = only with --record)
  record_min_free_min: 10.0     # start-up refuses a recording directory without room for this many minutes
