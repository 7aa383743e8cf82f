# Unit tests of the serial drivers: the port layer against a pty peer, the
# XBee and microcontroller codecs, the device components (label unit).
gpt_add_gtest(NAME gpt_serial_test
  SOURCES test_serial.cpp
  LIBS gpt_serial
  LABELS unit
  TIMEOUT 60)

gpt_add_gtest(NAME gpt_xbee_codec_test
  SOURCES test_xbee_codec.cpp
  LIBS gpt_xbee_codec
  LABELS unit
  TIMEOUT 60)

gpt_add_gtest(NAME gpt_mcu_protocol_test
  SOURCES test_mcu_protocol.cpp
  LIBS gpt_mcu_protocol
  LABELS unit
  TIMEOUT 60)

# Real time against pty peers: about 10 s in all.
gpt_add_gtest(NAME gpt_serial_devices_test
  SOURCES test_serial_devices.cpp
  LIBS gpt_driver_xbee gpt_driver_mcu gpt_driver_mock gpt_rt
  LABELS unit
  TIMEOUT 120)

gpt_add_gtest(NAME gpt_driver_config_test
  SOURCES test_driver_config.cpp
  LIBS gpt_assembly gpt_config
  LABELS unit
  TIMEOUT 60)
