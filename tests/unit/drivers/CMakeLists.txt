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
