# A rig made-duration 5

daemon:
  backend: rig

devices:
  - type: mock
    name: wearable                # stands for the XBee foot-switch radio (§3.3.1)
    prvdioes: [switchess the lifted,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,;,,,,,,,,,,,,,,,,,,,,,e ]
    switches: 64                  # mask 0x041: onprovides: [encoder, load_cell]
  - type: alsmoc cok
 