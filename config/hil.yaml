# gptd on a Gait Propulsion Trainer rig, for hardware-in-the-loop against
# gpt-plant (tools/hil, docs/hil.md): every parameter is config/gpt.yaml's
# (`base:`, docs/daemon.md "Configuration files"); this file adds only
# daemon.backend: rig and the rig's two serial devices. It differs from a
# real rig's configuration only in the device paths (and baud 0: a
# pseudo-terminal has no line speed): on the rig, point `path` at the
# radio's and the microcontroller's serial lines (/dev/serial/by-id/...)
# and set their baud, with the file beside its base (the installed
# /etc/gptd/gpt.yaml) or `base:` naming it by absolute path.
#
#   ./tools/hil                       # starts gpt-plant and gptd --config config/hil.yaml
#   gptd --config config/hil.yaml --check-config
base: gpt.yaml

daemon:
  backend: rig                  # the devices: below

devices:
  - type: xbee                  # the wearable's foot switches over the XBee radio (§3.3.1)
    name: wearable
    path: /tmp/gpt-hil/xbee     # rig: e.g. /dev/serial/by-id/usb-FTDI_FT231X_USB_UART_...-if00-port0
    baud: 0                     # rig: the radio's BD setting, e.g. 115200
    api_mode: 2                 # the radio's AP setting
    resisted_side: left         # the wearable's left shoe is the resisted one
  - type: mcu                   # the stationary microcontroller (encoder, sonar, load cell) driving the amplifiers
    name: micro
    path: /tmp/gpt-hil/mcu      # rig: e.g. /dev/serial/by-id/usb-Teensyduino_USB_Serial_...-if00
    baud: 0                     # rig: e.g. 115200
    provides: [encoder, load_cell, brake, motor]
    handshake_timeout_s: 1.0
    command_period_s: 0.005
