#pragma once
/// FC_HOSTDEV marks functions callable from host code and (later) CUDA device code.
/// The contact laws use it so that the CPU and a future CUDA driver share one law.
#if defined(__CUDACC__)
#define FC_HOSTDEV __host__ __device__
#else
#define FC_HOSTDEV
#endif
