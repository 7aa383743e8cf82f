# A rig made of mock device components (gpt/drivers/mock_device.hpp): the
# configuration path of a real rig (daemon.backend: rig, one devices: entry
# per component) without hardware, to bring up a control PC before the
# drivers are wired. Every other key takes the embedded GPT defaults
# (config/gpt.yaml lists them). The mock wearable reports both feet down, so
# the state machine stays in Non-Resisting after a Start; the outputs go
# nowhere. See docs/devices.md.
#
#   gptd --config config/rig-bench.yaml --check-config
#   gptd --config config/rig-bench.yaml --duration 5

daemon:
  backend: rig

devices:
  - type: mock
    name: wearable                # stands for the XBee foot-switch radio (§3.3.1)
    provides: [switches]
    switches: 65                  # mask 0x041: one resisted and one unresisted metatarsal switch closed
  - type: mock
    name: micro                   # stands for the stationary microcontroller (encoder, load cell)
    provides: [encoder, load_cell]
  - type: mock
    name: amplifiers              # stands for the brake and motor current amplifiers
    provides: [brake, motor]
