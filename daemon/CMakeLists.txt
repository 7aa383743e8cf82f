add_subdirectory(rt)
add_subdirectory(yamlcheck)
add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(panel)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/CMakeLists.txt)
  add_subdirectory(runtime)
endif()
add_subdirectory(recording)
# gptd's DDS module (daemon/dds, gpt/dds/daemon_module.hpp): in the build
# tree build/lib/gptd, installed to LIBDIR/gptd; gptd looks in both places
# relative to its own directory (GPT_DDS_MODULE_FROM_BIN, then ../lib/gptd).
set(GPT_DDS_MODULE_BUILD_DIR lib/gptd)
set(GPT_DDS_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/gptd)
file(RELATIVE_PATH GPT_DDS_MODULE_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/gptd)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
add_subdirectory(gptd)
