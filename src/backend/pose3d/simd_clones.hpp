#pragma once
// The pose step's array kernels built twice, for AVX2 and for the build's x86-64 baseline (SSE2); the
// dynamic loader picks one for the CPU at start-up (GCC function multiversioning, an ifunc).
// AVX2 without FMA: GCC's vectoriser keeps each element's IEEE operations and their order (it does not
// reassociate without -ffast-math), four lanes instead of two, so both clones give the same bits.
// Eigen's packets stay SSE2 inside them (its choice is made per file by the preprocessor), so its
// reductions keep their order too. GCC only (Clang 14 names the dispatcher apart from the function, so
// calls from other files would not link); empty where the build already targets AVX2, or off x86-64 /
// ELF. The kernels' bit-for-bit tests (tests/backend/pose3d) check the clone the test machine runs.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && !defined(__AVX2__)
#define ES_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define ES_AVX2_CLONES
#endif
/// For a helper that must be inlined into its caller's clone (a call would run the baseline form).
#define ES_INLINE_INTO_CLONES __attribute__((always_inline)) inline
