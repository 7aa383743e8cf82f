cmake_minimum_required(VERSION 3.25)
project(gptd VERSION 0.1.0 DESCRIPTION "Gait Propulsion Trainer control daemon" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(GPT_BUILD_TESTS "Build the test suite" ON)
option(GPT_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(GPT_FUZZ_SUBBUILD "Internal: the clang sub-build that builds only the fuzzers" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(GptFuzz)
if(GPT_FUZZ_SUBBUILD)
  add_custom_target(gpt_fuzzers)
endif()

include(GNUInstallDirs)

# Every dependency comes from Debian's packages (see tools/setup).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(Threads REQUIRED)

add_library(gpt_warnings INTERFACE)
target_compile_options(gpt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${GPT_WARNINGS_AS_ERRORS}>:-Werror>)

# Software version, baked into gptd and every recording it writes:
# PROJECT_VERSION+<git describe>, worked out at every build (not only at
# configure time), so a rebuilt binary names the commit it was built from.
set(GPT_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/version/gpt_version.hpp)
add_custom_target(gpt_version ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DOUT=${GPT_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/GptVersion.cmake
  BYPRODUCTS ${GPT_VERSION_HEADER}
  COMMENT "Software version (git describe)"
  VERBATIM)

add_subdirectory(drivers)
add_subdirectory(daemon)
foreach(dir plant tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(GPT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(rapidcheck REQUIRED)
  gpt_fuzz_subbuild()
  add_subdirectory(tests)
elseif(GPT_FUZZ_SUBBUILD)
  add_subdirectory(tests/fuzz)
endif()

install(FILES config/gpt.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/gptd)
