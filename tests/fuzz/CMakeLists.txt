# libFuzzer targets: one executable per fuzz_*.cpp, linked with the fuzzer's main (see run.sh).
file(GLOB _fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(_source ${_fuzz_sources})
  get_filename_component(_name ${_source} NAME_WE)
  add_executable(${_name} ${_source})
  target_link_libraries(${_name} PRIVATE brickyard_experiments brickyard_warnings)
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
