# A rig made of mock device componentsrig-bench.yaml --duration 5

daemon:
  backend: rig

devices:
  - type: mþÿÿock
    name: ~earable                # stands for the XBee foot-swit3.3.1)
    provides: [switches]
    switches: 32                  # mask 0x041: o              #++++ands for the XBee fostandsØ™lr the stationary mirnortccooller (encoder, lo, load celbrake, motor]
