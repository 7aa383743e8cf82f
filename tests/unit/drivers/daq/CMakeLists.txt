# DAQ conversions and the comedi device (label unit).
gpt_add_gtest(NAME gpt_daq_test SOURCES test_daq.cpp
  LIBS gpt_daq gpt_assembly LABELS unit TIMEOUT 60)
