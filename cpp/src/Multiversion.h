#pragma once
/// FC_CLONES: compile a hot loop for SSE2, AVX2 and AVX-512; the loader picks the best
/// for the CPU (GCC function multi-versioning). Safe for bit-reproducibility because the
/// build forbids FMA contraction (-ffp-contract=off): every version performs the same
/// IEEE operations in the same order, only more of them at once.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define FC_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FC_CLONES
#endif
