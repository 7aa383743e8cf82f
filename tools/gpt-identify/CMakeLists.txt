# gpt-identify-run: the C++ runner of the adaptive identification (§2.3.2);
# gpt-identify (tools/analysis) runs it, summarises and plots.
add_library(gpt_identify STATIC ident_run.cpp)
target_include_directories(gpt_identify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gpt_identify PUBLIC gpt_core gpt_plant PRIVATE gpt_warnings)
add_executable(gpt-identify-run main.cpp)
target_link_libraries(gpt-identify-run PRIVATE gpt_identify gpt_config gpt_yamlcheck CLI11::CLI11 gpt_warnings)
install(TARGETS gpt-identify-run RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
