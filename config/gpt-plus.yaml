# gptd parameters: config/gpt.yaml with every controller option beyond the
# seed switched on (docs/control-core.md "Options beyond the seed"): force on
# target (force_loop), faster release (release_boost), less drag (drag_comp),
# predictive gait timing (predict) and the walking-angle compensation (§3.7, operator setting
# walking_angle_comp starts at 1). Every other value is config/gpt.yaml's
# (`base:`, docs/daemon.md "Configuration files").
# Validate with: gptd --check-config --config config/gpt-plus.yaml
base: gpt.yaml

brake:
  compensate_walking_angle: true   # §3.7: operator setting walking_angle_comp starts at 1 (torque F·r·cos α)

force_loop:
  enabled: true                 # force on target: learned correction of eq. 3.3.2, shaped ramp, motor trim

release_boost:
  torque_Nm: 0.3                # forward unwinding torque at the end of a resisted step (0 = the seed)

drag_comp:
  torque_Nm: 0.110              # friction compensation while paying out beyond §3.3.3's (0 = the seed)

predict:
  enabled: true                 # predictive gait timing: early onset ramp and early release (docs/control-core.md)
