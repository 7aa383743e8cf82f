include(GoogleTest)

# gpt_add_gtest(NAME name SOURCES ... LIBS ... LABELS ... [RESOURCE_LOCK lock] [RUN_SERIAL])
# RESOURCE_LOCK: the executable's tests never run at the same time as any
# other test holding the same lock (tests sharing one DDS domain).
# RUN_SERIAL: they run with no other test beside them (a bound measured in
# real time on a 2-core machine, which a test next to it would share).
function(gpt_add_gtest)
  cmake_parse_arguments(A "RUN_SERIAL" "NAME;TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_LIBS} GTest::gtest GTest::gtest_main gpt_warnings)
  target_include_directories(${A_NAME} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  # Every test that touches DDS stays on the loopback interface.
  set(lock)
  if(A_RESOURCE_LOCK)
    set(lock RESOURCE_LOCK ${A_RESOURCE_LOCK})
  endif()
  if(A_RUN_SERIAL)
    list(APPEND lock RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${A_NAME} PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT} ${lock}
    ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_SOURCE_DIR}/config/dds/loopback.xml"
    DISCOVERY_TIMEOUT 60)
endfunction()

# Each area owns one CMakeLists.txt below; they are independent.
foreach(dir unit/core unit/config unit/plant unit/gptd unit/recording unit/drivers unit/drivers/canopen unit/drivers/daq integration/hil integration/can integration/plant integration/identify integration/daemon integration/dds integration/security bench analysis)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(integration/console)
add_subdirectory(unit/panel)
add_subdirectory(integration/panel)
add_subdirectory(fuzz)
add_subdirectory(soak)
