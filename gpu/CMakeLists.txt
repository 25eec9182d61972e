# gpu/: the only folder that knows CUDA. Host headers carry no CUDA types; the CPU reference raycaster
# shares its math with the kernels through __host__ __device__ headers and builds without nvcc.
file(GLOB BRICKYARD_GPU_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(brickyard_gpu STATIC ${BRICKYARD_GPU_HOST_SOURCES})
target_link_libraries(brickyard_gpu PUBLIC brickyard_core PRIVATE brickyard_warnings)
# BRICKYARD_FMA changes the raycaster's arithmetic on both sides (gpu/ray_math.hpp madd_r), so it is public: the CPU
# reference, the kernels and every test that includes ray_math.hpp must agree.
if(BRICKYARD_FMA)
  target_compile_definitions(brickyard_gpu PUBLIC BRICKYARD_FMA=1)
endif()
if(BRICKYARD_CUDA)
  file(GLOB BRICKYARD_GPU_CUDA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cu)
  target_sources(brickyard_gpu PRIVATE ${BRICKYARD_GPU_CUDA_SOURCES})
  target_compile_definitions(brickyard_gpu PUBLIC BRICKYARD_HAVE_CUDA=1)
  target_link_libraries(brickyard_gpu PRIVATE CUDA::cudart)
  # -fmad=false: the kernels do the same IEEE float operations as the CPU reference (no fused multiply-adds), so
  # GPU and CPU images differ only by the texture unit's interpolation weights, and the generator's voxels match
  # the CPU's bit for bit.
  target_compile_options(brickyard_gpu PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo -fmad=false -Xptxas=-warn-spills>)
  set_target_properties(brickyard_gpu PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
  if(BRICKYARD_FORCE_OCCUPANCY)
    target_compile_definitions(brickyard_gpu PRIVATE BRICKYARD_FORCE_OCCUPANCY=1)
  endif()
  if(BRICKYARD_TF_PAIRS)
    target_compile_definitions(brickyard_gpu PRIVATE BRICKYARD_TF_PAIRS=1)
  endif()
  if(BRICKYARD_SYNC_LANE_EXIT)
    target_compile_definitions(brickyard_gpu PRIVATE BRICKYARD_SYNC_LANE_EXIT=1)
  endif()

  # The GPU speed benchmark (plain executable: the GPU machine may lack Google Benchmark).
  add_executable(brickyard_gpu_speed ${CMAKE_CURRENT_SOURCE_DIR}/tools/gpu_speed.cpp)
  target_link_libraries(brickyard_gpu_speed PRIVATE brickyard_gpu brickyard_warnings)
  set_target_properties(brickyard_gpu_speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
else()
  target_compile_definitions(brickyard_gpu PUBLIC BRICKYARD_HAVE_CUDA=0)
endif()

# A CPU model of which samples the line orders' warps fetch together (README, Speed); no CUDA needed.
add_executable(brickyard_line_model ${CMAKE_CURRENT_SOURCE_DIR}/tools/line_model.cpp)
target_link_libraries(brickyard_line_model PRIVATE brickyard_gpu brickyard_warnings)
set_target_properties(brickyard_line_model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
