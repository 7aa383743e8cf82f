# gpt-analyze and gpt-calibrate: Python 3 with Debian's python3-numpy, -scipy,
# -pandas, -matplotlib and -yaml (tools/setup). The package gpt_analysis is
# copied to <build>/share/gptd/python and installed to <prefix>/share/gptd/python;
# the entry scripts in bin/ find it relative to themselves.
set(GPT_PYTHON3 /usr/bin/python3 CACHE FILEPATH
  "Python 3 of the analysis tools (Debian's, which has python3-numpy, -scipy, -pandas, -matplotlib)")

execute_process(COMMAND ${GPT_PYTHON3} -c "import numpy, scipy, pandas, matplotlib, yaml"
  RESULT_VARIABLE _gpt_py_rc OUTPUT_QUIET ERROR_QUIET)
if(_gpt_py_rc EQUAL 0)
  set(GPT_ANALYSIS_PYTHON_OK ON CACHE INTERNAL "")
else()
  set(GPT_ANALYSIS_PYTHON_OK OFF CACHE INTERNAL "")
  message(WARNING "${GPT_PYTHON3} lacks numpy/scipy/pandas/matplotlib/yaml: gpt-analyze and gpt-calibrate "
                  "are installed but will not run (install the packages listed in tools/setup)")
endif()

file(GLOB _gpt_pkg CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gpt_analysis/*.py)
set(_gpt_pkg_dst ${CMAKE_BINARY_DIR}/share/gptd/python/gpt_analysis)
set(_gpt_pkg_out)
foreach(f IN LISTS _gpt_pkg)
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${_gpt_pkg_dst}/${n}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gpt_pkg_dst}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${_gpt_pkg_dst}/${n}
    DEPENDS ${f} VERBATIM)
  list(APPEND _gpt_pkg_out ${_gpt_pkg_dst}/${n})
endforeach()
add_custom_target(gpt_analysis ALL DEPENDS ${_gpt_pkg_out})

foreach(tool gpt-analyze gpt-calibrate gpt-identify gpt-recalibrate)
  configure_file(${tool}.in ${CMAKE_BINARY_DIR}/bin/${tool} @ONLY
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  install(PROGRAMS ${CMAKE_BINARY_DIR}/bin/${tool} DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
install(FILES ${_gpt_pkg} DESTINATION ${CMAKE_INSTALL_DATADIR}/gptd/python/gpt_analysis)
