# Brake calibration run of §2.3.1 on the chapter-3 rig (§3.3.2, Fig. 3.3),
# run with config/gpt-calibration.yaml:
#   gptd --sim --fast --no-dds --config config/gpt-calibration.yaml \
#        --scenario config/scenarios/brake-calibration.yaml --record DIR
# §2.3.1: "selected currents were applied in sequence. For each current
# value, the experimenter held the force sensor and moved away from the
# prototype to measure the cable tension". The experimenter here is the
# plant's hand-held user: a steady pull, walking away at a constant
# 0.25 m/s (a 3 Hz position servo, so the speed holds whatever the brake
# does). The brake is speed-independent (§2.3.1), so the speed only sets how
# far the run goes.
#
# Timing: Start at 1 s; the schedule is (2·8 − 1) levels × 2 s = 30 s, then
# the 0.2 s release, so the run ends near 31.2 s. The hand pulls for
# 10 m / 0.25 m/s = 40 s (longer than the run), then pauses and walks back.
# end_time_s 35: the trial is saved when the daemon is back in Idle.
name: brake-calibration
description: "Brake calibration run (section 2.3.1, Fig. 3.3): stepped brake current rising then falling while the experimenter pulls the cable steadily"
seed: 2301
end_time_s: 35

rig:
  kind: gpt                     # the chapter-3 rig (§3.3.2); every other rig value = RigParams defaults

subject:
  mass_kg: 70.0                 # the experimenter (not in the seed); the hand servo's stiffness scales with it

walk:
  kind: hand                    # a steady pull (no gait): the experimenter holds the cable
  start_x_m: 0.5                # standing near the device, cable attached
  hand_speed_m_s: 0.25          # walking away slowly and steadily
  hand_travel_m: 10.0           # longer than the run needs (0.25 m/s × 31 s ≈ 7.8 m)
  hand_pause_s: 1.0

sensors: {}                     # SensorParams defaults: 62.5 Hz load cell (§2.2.2)

faults: []

script:
  - {t_s: 1, command: start, subject: 0, force_N: 0}   # begins the calibration schedule
