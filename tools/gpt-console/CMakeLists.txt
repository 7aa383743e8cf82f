# gpt-console: the operator's console in a browser (docs/console.md).
#
# Dependencies, all Debian packages (tools/setup):
#   libcivetweb-dev  HTTP + WebSocket server. Its CMake config
#                    (civetweb-targets.cmake) also imports the `civetweb`
#                    server program and fails when /usr/bin/civetweb is absent,
#                    so the `civetweb` package is installed beside it.
#   nlohmann-json3-dev  JSON.
#   libjs-chart.js   Chart.js, served to the page from /usr/share/javascript.
#   libssl-dev       OpenSSL 3: TLS (civetweb dlopens libssl.so, see
#                    civetweb_openssl3.c), PBKDF2 password hashes, RAND_bytes.
find_program(GPT_CIVETWEB_PROGRAM civetweb)
if(NOT GPT_CIVETWEB_PROGRAM)
  message(FATAL_ERROR "gpt-console: Debian's civetweb CMake config needs /usr/bin/civetweb: "
    "apt-get install civetweb libcivetweb-dev (tools/setup does)")
endif()
find_package(civetweb 1.15 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
set(GPT_CONSOLE_CHARTJS "/usr/share/javascript/chart.js/chart.min.js" CACHE FILEPATH
  "Chart.js served by gpt-console as /vendor/chart.min.js (Debian: libjs-chart.js)")
if(NOT EXISTS "${GPT_CONSOLE_CHARTJS}")
  message(FATAL_ERROR "gpt-console: ${GPT_CONSOLE_CHARTJS} not found: apt-get install libjs-chart.js")
endif()

find_package(OpenSSL 3 REQUIRED)

# The parser and the DDS hub as a library, so tests can use them directly.
add_library(gpt_console STATIC command_json.cpp hub.cpp server.cpp users.cpp sessions.cpp operator_link.cpp)
target_include_directories(gpt_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gpt_console PUBLIC gpt_dds nlohmann_json::nlohmann_json civetweb::civetweb
  OpenSSL::SSL OpenSSL::Crypto ${CMAKE_DL_LIBS} PRIVATE gpt_warnings)

# Debian's libcivetweb 1.15 cannot load OpenSSL 3 by itself (one function
# it looks up by name is a macro there): this library, soname libssl.so,
# supplies it (civetweb_openssl3.c). It sits in <prefix>/LIBDIR/gpt-console,
# in the build tree as in the install tree, and gpt-console loads it from
# there relative to its own binary when it serves TLS.
set(GPT_CONSOLE_TLS_SHIM_DIR ${CMAKE_INSTALL_LIBDIR}/gpt-console)
add_library(gpt_console_openssl3 SHARED civetweb_openssl3.c)
target_link_libraries(gpt_console_openssl3 PRIVATE OpenSSL::SSL)
set_target_properties(gpt_console_openssl3 PROPERTIES
  OUTPUT_NAME civetweb-openssl3 NO_SONAME ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${GPT_CONSOLE_TLS_SHIM_DIR}
  C_VISIBILITY_PRESET hidden)
target_link_options(gpt_console_openssl3 PRIVATE "LINKER:-soname,libssl.so")

add_executable(gpt-console main.cpp)
target_link_libraries(gpt-console PRIVATE gpt_console CLI11::CLI11 gpt_warnings)
target_compile_definitions(gpt-console PRIVATE GPT_CONSOLE_CHARTJS="${GPT_CONSOLE_CHARTJS}"
  GPT_CONSOLE_TLS_SHIM="${GPT_CONSOLE_TLS_SHIM_DIR}/libcivetweb-openssl3.so")
add_dependencies(gpt-console gpt_console_openssl3)

# The page is read at run time from <bin>/../share/gpt-console (the build
# tree mirrors the install tree: build/bin and build/share/gpt-console).
set(GPT_CONSOLE_WEB_FILES index.html console.js console.css)
foreach(f ${GPT_CONSOLE_WEB_FILES})
  list(APPEND _web_src ${CMAKE_CURRENT_SOURCE_DIR}/web/${f})
  list(APPEND _web_out ${CMAKE_BINARY_DIR}/share/gpt-console/${f})
endforeach()
add_custom_command(OUTPUT ${_web_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share/gpt-console
  COMMAND ${CMAKE_COMMAND} -E copy ${_web_src} ${CMAKE_BINARY_DIR}/share/gpt-console/
  DEPENDS ${_web_src}
  COMMENT "gpt-console: page files -> share/gpt-console")
add_custom_target(gpt-console-web ALL DEPENDS ${_web_out})
add_dependencies(gpt-console gpt-console-web)

install(TARGETS gpt-console RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS gpt_console_openssl3 LIBRARY DESTINATION ${GPT_CONSOLE_TLS_SHIM_DIR})
install(FILES ${_web_src} DESTINATION ${CMAKE_INSTALL_DATADIR}/gpt-console)
