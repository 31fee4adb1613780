#pragma once
/// FC_HOSTDEV marks functions callable from host code and (later) CUDA device code.
/// The contact laws use it so that the CPU and a future CUDA driver share one law.
#if defined(__CUDACC__)
#define FC_HOSTDEV __host__ __device__
#else
#define FC_HOSTDEV
#endif

/// Force inlining of the small law functions into the drivers' pair loops (measured:
/// without it GCC keeps the pair evaluation out of line and the dense step costs ~10 % more).
#if defined(__GNUC__)
#define FC_INLINE inline __attribute__((always_inline))
#else
#define FC_INLINE inline
#endif
