# gptd for the brake calibration run of §2.3.1 (§3.3.2, Fig. 3.3): every
# value is config/gpt.yaml's except calibration.enabled. Start then steps the
# brake current through the schedule of the `calibration` section (rising,
# then falling, dwell_s at each level) while the motor only cancels friction
# (§3.3.3); the experimenter walks away pulling the cable steadily. The run
# ends by itself (brake released over brake.release_time_s, trial saved), on
# Stop, on a fault, or when the load cell reads above supervisor.max_force_N.
# Fit the recording with: gpt-calibrate --from-recording DIR (docs/analysis.md).
# Validate with: gptd --check-config --config config/gpt-calibration.yaml
base: gpt.yaml                  # every value not below is config/gpt.yaml's (docs/daemon.md "Configuration files")

calibration:
  enabled: true
  start_current_A: 0.02         # first level (above eq. 3.3.2's 0.016 A dead zone)
  max_current_A: 0.15           # top level (eq. 3.3.2: 0.1445 A at 84 N, Table 3.3's top force)
  steps: 8                      # levels rising (the falling branch has one fewer)
  dwell_s: 2.0                  # time at each level
