# DAQ boards through comedilib (libcomedi-dev): the conversions (pure,
# through comedilib's converters) and the "comedi" device component.
pkg_check_modules(COMEDI REQUIRED IMPORTED_TARGET comedilib)
add_library(gpt_daq STATIC src/conversion.cpp src/comedi_device.cpp)
target_include_directories(gpt_daq PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_daq PUBLIC gpt_backend gpt_serial gpt_yamlcheck gpt_rt PkgConfig::COMEDI Threads::Threads
  PRIVATE gpt_warnings)
