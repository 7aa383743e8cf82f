# The trial CSV: schema, writer, reader (one source for the recorder,
# gpt-record, tests and the analysis tools).
add_library(gpt_recording STATIC src/schema.cpp)
target_include_directories(gpt_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gpt_recording PRIVATE gpt_warnings)

add_executable(gpt-recording-schema src/print_schema.cpp)
target_link_libraries(gpt-recording-schema PRIVATE gpt_recording)
set(GPT_RECORDING_SCHEMA ${CMAKE_BINARY_DIR}/share/gptd/recording_schema.json)
add_custom_command(OUTPUT ${GPT_RECORDING_SCHEMA}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share/gptd
  COMMAND gpt-recording-schema ${GPT_RECORDING_SCHEMA}
  DEPENDS gpt-recording-schema
  COMMENT "Writing share/gptd/recording_schema.json")
add_custom_target(gpt_recording_schema ALL DEPENDS ${GPT_RECORDING_SCHEMA})
install(FILES ${GPT_RECORDING_SCHEMA} DESTINATION ${CMAKE_INSTALL_DATADIR}/gptd)
