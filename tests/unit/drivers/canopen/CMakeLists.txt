# CANopen codecs, master, drive emulator, slcan (label unit).
gpt_add_gtest(NAME gpt_canopen_test
  SOURCES test_cia301.cpp test_cia402.cpp test_master.cpp test_drive_emulator.cpp test_slcan.cpp
  LIBS gpt_canopen LABELS unit TIMEOUT 60)

# slcan over a pseudo-terminal, SocketCAN where the kernel has it, the
# device component with unplug and replug (label unit: a few seconds).
gpt_add_gtest(NAME gpt_can_link_test SOURCES test_can_link.cpp
  LIBS gpt_canopen_io gpt_driver_mock LABELS unit TIMEOUT 120)

gpt_add_gtest(NAME gpt_canopen_config_test SOURCES test_canopen_config.cpp
  LIBS gpt_assembly LABELS unit TIMEOUT 60)
