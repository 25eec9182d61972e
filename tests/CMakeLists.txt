include(GoogleTest)

# One GoogleTest binary per folder under test; sources are picked up from the folder.
function(brickyard_test_suite name folder)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT _sources)
    return()
  endif()
  add_executable(${name} ${_sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main brickyard_warnings)
  target_compile_definitions(${name} PRIVATE BRICKYARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             BRICKYARD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

# What several suites share (tests/support): hand-built traces.
add_library(brickyard_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/trace_fixture.cpp)
target_link_libraries(brickyard_test_support PUBLIC brickyard_sim GTest::gtest PRIVATE brickyard_warnings)

brickyard_test_suite(brickyard_core_tests core brickyard_core)
brickyard_test_suite(brickyard_sim_tests sim brickyard_sim brickyard_test_support)
if(TARGET brickyard_simgrid)
  target_link_libraries(brickyard_sim_tests PRIVATE brickyard_simgrid)
endif()
brickyard_test_suite(brickyard_gpu_tests gpu brickyard_gpu)
brickyard_test_suite(brickyard_experiments_tests experiments brickyard_experiments brickyard_test_support)
if(TARGET brickyard_experiments_tests AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  # The determinism test also runs the binary under mpirun with 1, 2 and 3 ranks.
  target_compile_definitions(brickyard_experiments_tests PRIVATE BRICKYARD_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

if(BRICKYARD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
    if(_bench_sources)
      add_executable(brickyard_bench ${_bench_sources})
      target_link_libraries(brickyard_bench PRIVATE brickyard_core brickyard_sim benchmark::benchmark benchmark::benchmark_main brickyard_warnings)
      set_target_properties(brickyard_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
    endif()
  else()
    message(STATUS "Google Benchmark not found: brickyard_bench is not built")
  endif()
endif()

# Every shipped experiment file and CLI example runs as a smoke test (see tests/smoke.cmake).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/smoke.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/smoke.cmake)
endif()
