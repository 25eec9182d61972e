#pragma once
// Qualifier for functions shared by the CUDA kernels and the CPU reference: __host__ __device__ under nvcc, nothing
// under a plain C++ compiler, so the same header builds in a CPU-only build.
#if defined(__CUDACC__)
#define BRICKYARD_HD __host__ __device__ __forceinline__
#else
#define BRICKYARD_HD inline
#endif
