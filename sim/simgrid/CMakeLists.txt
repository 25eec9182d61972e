# sim/simgrid/: the SimGrid replay of a frame's transfers, the reference network model. Only built where SimGrid is
# found (top-level CMakeLists.txt); the core simulator never links it.
add_library(brickyard_simgrid STATIC simgrid_replay.cpp)
target_link_libraries(brickyard_simgrid PUBLIC brickyard_sim PRIVATE PkgConfig::SIMGRID brickyard_warnings)
target_compile_definitions(brickyard_simgrid PUBLIC BRICKYARD_HAVE_SIMGRID=1)
