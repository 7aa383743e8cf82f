# gptd on a Gait Propulsion Trainer rig whose motor is a CANopen CiA 402
# drive, for hardware-in-the-loop against gpt-plant --actuators can
# (tools/hil --actuators can, docs/hil.md): every parameter is
# config/gpt.yaml's (`base:`, docs/daemon.md "Configuration files"); this
# file adds only daemon.backend: rig and the devices of config/hil.yaml with
# the motor moved from the microcontroller to the drive behind an slcan
# adapter. It differs from a real rig's configuration only in the device
# paths (and baud 0: a pseudo-terminal has no line speed): on the rig, point
# `path` at the radio's and the microcontroller's serial lines and `port` at
# the slcan adapter's (/dev/serial/by-id/...), and set their baud, with the
# file beside its base (the installed /etc/gptd/gpt.yaml) or `base:` naming
# it by absolute path.
#
#   ./tools/hil --actuators can       # starts gpt-plant --actuators can and gptd --config config/hil-can.yaml
#   gptd --config config/hil-can.yaml --check-config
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
  - type: mcu                   # the stationary microcontroller (encoder, load cell) driving the brake amplifier
    name: micro
    path: /tmp/gpt-hil/mcu      # rig: e.g. /dev/serial/by-id/usb-Teensyduino_USB_Serial_...-if00
    baud: 0                     # rig: e.g. 115200
    provides: [encoder, load_cell, brake]
    handshake_timeout_s: 1.0
    command_period_s: 0.005
  - type: canopen               # the motor: a CiA 402 drive in cyclic synchronous torque mode (docs/protocols.md)
    name: drive
    transport: slcan            # rig: slcan adapter (or transport: socketcan, interface: can0)
    port: /tmp/gpt-hil/can      # rig: e.g. /dev/serial/by-id/usb-CANable_..._-if00
    baud: 0
    bitrate: 500000             # the CAN bus's bit rate
    node: 1
    sync_period_s: 0.002
    heartbeat_period_s: 0.05
    heartbeat_timeout_s: 0.2
    rpdo_deadline_s: 0.05       # the drive removes torque by itself 50 ms after the last command
    rated_current_A: 3.94       # DCM50207 continuous current (§2.2.1): 1000 per mille of 0x6071
    max_current_A: 3.94
    direction: 1
