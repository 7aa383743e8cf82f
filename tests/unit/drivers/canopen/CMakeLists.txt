# CANopen codecs, master, drive emulator, slcan (label unit).
gpt_add_gtest(NAME gpt_canopen_test
  SOURCES test_cia301.cpp test_cia402.cpp test_master.cpp test_drive_emulator.cpp test_slcan.cpp
  LIBS gpt_canopen LABELS unit TIMEOUT 60)
