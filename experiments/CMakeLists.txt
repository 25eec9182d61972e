# experiments/: the edge. JSON, command line, sweeps, result files, MPI.
file(GLOB BRICKYARD_EXP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER BRICKYARD_EXP_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(brickyard_experiments STATIC ${BRICKYARD_EXP_SOURCES})
target_link_libraries(brickyard_experiments
  PUBLIC brickyard_core brickyard_sim brickyard_gpu nlohmann_json::nlohmann_json Boost::program_options
  PRIVATE brickyard_warnings)
target_compile_definitions(brickyard_experiments PUBLIC
  BRICKYARD_VERSION="${PROJECT_VERSION}" BRICKYARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(MPI_CXX_FOUND)
  target_link_libraries(brickyard_experiments PUBLIC MPI::MPI_CXX)
  target_compile_definitions(brickyard_experiments PUBLIC BRICKYARD_HAVE_MPI=1)
else()
  target_compile_definitions(brickyard_experiments PUBLIC BRICKYARD_HAVE_MPI=0)
endif()

add_executable(brickyard main.cpp)
target_link_libraries(brickyard PRIVATE brickyard_experiments brickyard_warnings)
if(TARGET brickyard_simgrid)
  target_link_libraries(brickyard PRIVATE brickyard_simgrid)
endif()
set_target_properties(brickyard PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
