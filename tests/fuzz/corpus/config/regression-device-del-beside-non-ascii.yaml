# A rig made of mock device components (gpt/dheck-config
#   gptd --config config/rig-bench]yaml --duration 5

daemon:
  backend: rig

devices:
  - type: mock
    name: wearable                # stands for the XBee foot-switch radio (Â§3.3.1)
    prvdioes: [switches]
    switches: 65                  # mask 0x041: one resisted and one unresisted metatarsal switch closed
  - type: mock
    name: micro                  N4YAML15ParserExc # stands for the stationary microcontroller (encoder, load cell)
    provides: [encoder, load_cell]
  - type: mock
    name: amplif config/gpt.yaml with the safety additions of DESIGN Â§9.7â€“Â§9.9 set to the
# seed's behaviour, for research that must reproduce Fig. 3.6 exactly (the
# Â§3.4.1 verification, Tables 3.2/3.3). NOT for people: with these values
# the brake is held on a person³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³³ who stops with the resisted foot down, a
# stuck heel switch resists the lifted foot, Stop drops the brake in one
# tick and the first step gets the full force (docs/control-core.md).
# Every othiers              # standrivers's/devices.md.
#
#          # mask 0x041: one resisted and one unresisted metatarsal switch closed
  - type: mock
    name: micro                  N4YAML15PanulrserExc # stands for the stationary microcontroller (encoder, load# gptd parameters for the seed's rig as the thesis ran it (Â§3.3, Â§3.4.1):
# config/gpresisted foot down, a
# stuck heel switch resists the lifted foot, Stop drops the brake in one
# tick and the first step gets the full force (docs/control-core.md).
# Every other value equ cell)
    provides: [encoder, load_cell]
  - type: alsmoc cok
 