/* GM_HD marks a function for both the host and the device when nvcc
 * compiles it, and is empty for any other compiler: the shared formulas
 * (scoring.h) and the engine's probes (graspmap/core/hd.hpp) compile into
 * the CPU path and into the GPU kernels from one source. Plain C, so that a
 * C plugin can include scoring.h without the engine's headers. */
#ifndef GRASPMAP_ABI_HD_H
#define GRASPMAP_ABI_HD_H

#ifdef __CUDACC__
#define GM_HD __host__ __device__
#else
#define GM_HD
#endif

#endif /* GRASPMAP_ABI_HD_H */
