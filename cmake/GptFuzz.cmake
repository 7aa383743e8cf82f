# cmake/GptFuzz.cmake — libFuzzer targets, built by clang in a sub-build.
#
# The project's compiler is g++; libFuzzer comes with clang. So the main
# build configures this same source tree a second time in build/fuzz with
# clang and -fsanitize=address,undefined,fuzzer-no-link (GPT_FUZZ_SUBBUILD=ON)
# and builds only the target `gpt_fuzzers` there; the fuzzers land in the
# main build's bin/ (build/bin/fuzz_*). The main build registers one ctest
# test per fuzzer:
#
#   fuzz.<name>       label fuzz       GPT_FUZZ_SECONDS (default 10) of fuzzing
#                                      from the seed corpus, fixed seed
#   fuzz-long.<name>  label fuzz-long  GPT_FUZZ_LONG_RUNS (default 10 000 000)
#                                      executions; opt-in (excluded by the presets)
#
# Run one by hand for as long as you like:
#   build/bin/fuzz_config -max_total_time=3600 build/fuzz-corpus/fuzz_config tests/fuzz/corpus/config
# A finding is written as build/fuzz-artifacts/<name>-crash-<sha1>; replay it
# with `build/bin/<name> FILE`. Where clang or its fuzzer runtime is missing
# the tests skip (exit 77) saying so.
#
# gpt_add_fuzzer(NAME fuzz_x SOURCES a.cpp... LIBRARIES targets... [CORPUS dir])
#   The sources define extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t).
#   CORPUS is a directory of seed inputs relative to tests/fuzz/corpus.

set(GPT_FUZZ_SECONDS 10 CACHE STRING "Seconds of fuzzing per fuzzer in the ctest label fuzz")
set(GPT_FUZZ_LONG_RUNS 10000000 CACHE STRING "Executions per fuzzer in the ctest label fuzz-long")

function(gpt_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;CORPUS" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT F_NAME OR NOT F_SOURCES)
    message(FATAL_ERROR "gpt_add_fuzzer: NAME and SOURCES are required")
  endif()
  if(GPT_FUZZ_SUBBUILD)
    add_executable(${F_NAME} ${F_SOURCES})
    target_link_libraries(${F_NAME} PRIVATE ${F_LIBRARIES})
    target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
    set_target_properties(${F_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${GPT_FUZZ_BIN_DIR})
    add_dependencies(gpt_fuzzers ${F_NAME})
    return()
  endif()
  set(corpus "")
  if(F_CORPUS)
    set(corpus ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/${F_CORPUS})
  endif()
  set(runner ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzzer.sh)
  set(bin ${CMAKE_BINARY_DIR}/bin/${F_NAME})
  add_test(NAME fuzz.${F_NAME}
    COMMAND ${runner} ${bin} ${CMAKE_BINARY_DIR} ${corpus} -- -max_total_time=${GPT_FUZZ_SECONDS} -seed=1)
  set_tests_properties(fuzz.${F_NAME} PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77
    TIMEOUT 300 ENVIRONMENT "GPT_FUZZ_SKIP_REASON=${GPT_FUZZ_SKIP_REASON}")
  add_test(NAME fuzz-long.${F_NAME}
    COMMAND ${runner} ${bin} ${CMAKE_BINARY_DIR} ${corpus} -- -runs=${GPT_FUZZ_LONG_RUNS} -seed=2)
  set_tests_properties(fuzz-long.${F_NAME} PROPERTIES LABELS fuzz-long SKIP_RETURN_CODE 77
    TIMEOUT 0 ENVIRONMENT "GPT_FUZZ_SKIP_REASON=${GPT_FUZZ_SKIP_REASON}")
endfunction()

# The sub-build itself (called once from the top-level CMakeLists.txt of the
# main build).
function(gpt_fuzz_subbuild)
  find_program(GPT_CLANG clang)
  find_program(GPT_CLANGXX clang++)
  set(reason "")
  if(NOT GPT_CLANG OR NOT GPT_CLANGXX)
    set(reason "clang/clang++ not found (Debian packages clang, libclang-rt-dev)")
  else()
    execute_process(COMMAND ${GPT_CLANGXX} -print-file-name=libclang_rt.fuzzer-x86_64.a
      OUTPUT_VARIABLE rt OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(NOT rt OR NOT EXISTS "${rt}")
      set(reason "clang's libFuzzer runtime is missing (Debian package libclang-rt-dev)")
    endif()
  endif()
  if(reason)
    message(STATUS "Fuzzers not built: ${reason}")
    set(GPT_FUZZ_SKIP_REASON "${reason}" PARENT_SCOPE)
    return()
  endif()
  include(ExternalProject)
  set(flags "-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -fno-sanitize-recover=undefined")
  set(launcher "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  ExternalProject_Add(gpt-fuzzers
    SOURCE_DIR ${CMAKE_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/fuzz
    CMAKE_GENERATOR Ninja
    CMAKE_ARGS
      -DCMAKE_BUILD_TYPE=RelWithDebInfo
      -DCMAKE_C_COMPILER=${GPT_CLANG} -DCMAKE_CXX_COMPILER=${GPT_CLANGXX}
      "-DCMAKE_C_FLAGS=${flags}" "-DCMAKE_CXX_FLAGS=${flags}"
      -DGPT_FUZZ_SUBBUILD=ON -DGPT_BUILD_TESTS=OFF
      -DGPT_FUZZ_BIN_DIR=${CMAKE_BINARY_DIR}/bin
      ${launcher}
    BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target gpt_fuzzers
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
  set(GPT_FUZZ_SKIP_REASON "" PARENT_SCOPE)
endfunction()
