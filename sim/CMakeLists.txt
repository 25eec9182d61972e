# sim/: discrete-event engine, effects, cost sources, frame loop. Knows core, never JSON or CUDA.
file(GLOB BRICKYARD_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brickyard_sim STATIC ${BRICKYARD_SIM_SOURCES})
target_link_libraries(brickyard_sim PUBLIC brickyard_core PRIVATE brickyard_warnings)
if(SIMGRID_FOUND)
  add_subdirectory(simgrid)
endif()
