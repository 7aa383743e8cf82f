# DDS bridge: IDL types, the gpt_dds library (telemetry/events/
# status publisher, command validator). Cyclone DDS C API used from C++.
idlc_generate(TARGET gpt_dds_types FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/gpt.idl
  DEFAULT_EXTENSIBILITY final)

find_package(nlohmann_json 3.11 CONFIG REQUIRED)
# OpenSSL: the daemon names a command's sender by the GUID prefix its
# identity certificate yields (src/security.cpp, docs/security.md).
find_package(OpenSSL REQUIRED)
add_library(gpt_dds STATIC src/bridge.cpp src/client.cpp src/json.cpp src/names.cpp src/qos.cpp src/security.cpp)
target_include_directories(gpt_dds PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  # header-only parts of the runtime (SpscRing, TelemetrySample, mailbox)
  ${PROJECT_SOURCE_DIR}/daemon/runtime/include)
target_link_libraries(gpt_dds PUBLIC gpt_dds_types CycloneDDS::ddsc gpt_core gpt_backend gpt_rt Threads::Threads
  nlohmann_json::nlohmann_json
  PRIVATE gpt_warnings OpenSSL::Crypto)

# gptd's DDS side as a module (gpt/dds/daemon_module.hpp): gptd maps it,
# and with it Cyclone DDS, iceoryx and OpenSSL, only when DDS is on. Only
# its entry point is exported. GPT_DDS_MODULE_BUILD_DIR and
# GPT_DDS_MODULE_INSTALL_DIR (daemon/CMakeLists.txt) are where it goes;
# gptd looks for it relative to its own directory in both layouts.
add_library(gptd_dds MODULE src/daemon_module.cpp)
target_link_libraries(gptd_dds PRIVATE gpt_dds gpt_warnings)
target_link_options(gptd_dds PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(gptd_dds PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${GPT_DDS_MODULE_BUILD_DIR})
install(TARGETS gptd_dds LIBRARY DESTINATION ${GPT_DDS_MODULE_INSTALL_DIR})

install(FILES idl/gpt.idl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gpt/dds)
install(DIRECTORY include/gpt/dds DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gpt)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gpt.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gpt/dds)
