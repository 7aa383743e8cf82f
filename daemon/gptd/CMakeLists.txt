# The gptd program and its assembly: the device factory (sim | rig) and the
# scenario script translation. The runtime itself links neither the plant
# nor any driver; this folder joins them.
add_library(gpt_assembly STATIC src/devices.cpp src/script.cpp)
target_include_directories(gpt_assembly PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_assembly
  PUBLIC gpt_runtime gpt_config gpt_plant gpt_driver_mock gpt_driver_xbee gpt_driver_mcu gpt_canopen_io gpt_daq gpt_core gpt_yamlcheck
  PRIVATE gpt_warnings)

# gptd does not link the DDS side: it loads gptd_dds.so when DDS is on
# (src/dds_module.cpp), so a --no-dds run maps none of Cyclone DDS,
# iceoryx and OpenSSL. Building gptd builds the module.
add_executable(gptd main.cpp src/dds_module.cpp)
target_include_directories(gptd PRIVATE ${PROJECT_SOURCE_DIR}/daemon/dds/include ${CMAKE_BINARY_DIR}/generated/version)
target_link_libraries(gptd PRIVATE gpt_assembly gpt_runtime gpt_config gpt_plant gpt_core gpt_yamlcheck
  spdlog::spdlog CLI11::CLI11 ${CMAKE_DL_LIBS} gpt_warnings)
target_compile_definitions(gptd PRIVATE
  GPT_DDS_MODULE_FROM_BIN="${GPT_DDS_MODULE_FROM_BIN}" GPT_DDS_MODULE_BUILD_FROM_BIN="../${GPT_DDS_MODULE_BUILD_DIR}")
add_dependencies(gptd gptd_dds gpt_version)  # gpt_version.hpp: the software version, made at build time

# Installation: binary, systemd unit, sysusers.d entry (config/gpt.yaml is
# installed by the top level to ${CMAKE_INSTALL_SYSCONFDIR}/gptd).
set(GPT_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING "where gptd.service is installed (relative to prefix)")
set(GPT_SYSUSERSDIR "lib/sysusers.d" CACHE STRING "where the sysusers.d entry is installed (relative to prefix)")
install(TARGETS gptd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The shipped unit names /usr/local paths; the install step rewrites them
# for the prefix actually used (also `cmake --install --prefix P`, DESTDIR).
install(CODE "
  file(READ \"${gptd_SOURCE_DIR}/systemd/gptd.service\" _gpt_unit)
  string(REPLACE \"/usr/local/bin/gptd\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/gptd\" _gpt_unit \"\${_gpt_unit}\")
  string(REPLACE \"/usr/local/etc/gptd/\" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}/gptd/\" _gpt_unit \"\${_gpt_unit}\")
  set(_gpt_dst \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${GPT_SYSTEMD_UNITDIR}/gptd.service\")
  message(STATUS \"Installing: \${_gpt_dst}\")
  file(WRITE \"\${_gpt_dst}\" \"\${_gpt_unit}\")
")
install(FILES ${gptd_SOURCE_DIR}/systemd/gptd.sysusers DESTINATION ${GPT_SYSUSERSDIR} RENAME gptd.conf)
