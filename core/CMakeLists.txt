# core/: the paper's algorithms as pure functions over value types. Standard library only.
file(GLOB BRICKYARD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brickyard_core STATIC ${BRICKYARD_CORE_SOURCES})
target_include_directories(brickyard_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickyard_core PRIVATE brickyard_warnings)
