# Device components without hardware (rig bring-up, tests).
add_library(gpt_driver_mock STATIC src/mock_device.cpp)
target_include_directories(gpt_driver_mock PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_driver_mock PUBLIC gpt_backend gpt_yamlcheck PRIVATE gpt_warnings)
