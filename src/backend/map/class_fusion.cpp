#include "backend/map/class_fusion.hpp"

#include "core/log_prob.hpp"

namespace edgescene::map {

namespace {

constexpr float kTiny = 1e-37f;  // a product of likelihoods is rescaled so it stays above this

// Pairwise reductions over N values: GCC vectorises these without -ffast-math (a running `sum +=` /
// `max` stays scalar), and their order does not depend on the vector width.
template <int N>
[[gnu::always_inline]] inline float pairwise_max(const float* x) {
  if constexpr (N == 1) return x[0];
  else {
    const float a = pairwise_max<N / 2>(x), b = pairwise_max<N - N / 2>(x + N / 2);
    return a > b ? a : b;
  }
}
template <int N>
[[gnu::always_inline]] inline float pairwise_sum(const float* x) {
  if constexpr (N == 1) return x[0];
  else return pairwise_sum<N / 2>(x) + pairwise_sum<N - N / 2>(x + N / 2);
}

// always_inline: each wrapper below compiles this body for its own instruction set.
template <int N>
[[gnu::always_inline]] inline void fuse(std::uint16_t* code, const float* a, float scale, float floor) {
  float l[N], e[N];
#pragma omp simd
  for (int c = 0; c < N; ++c) l[c] = static_cast<float>(code[c]) * scale + fast_log(a[c] > kTiny ? a[c] : kTiny);
  const float m = pairwise_max<N>(l);
#pragma omp simd
  for (int c = 0; c < N; ++c) e[c] = fast_exp(l[c] - m);
  const float lse = m + fast_log(pairwise_sum<N>(e)), inv = 1.f / scale;
#pragma omp simd
  for (int c = 0; c < N; ++c) {
    const float x = l[c] - lse;
    code[c] = static_cast<std::uint16_t>((x < floor ? floor : (x > 0.f ? 0.f : x)) * inv + 0.5f);
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define EDGESCENE_FUSION_AVX2 1
__attribute__((target("avx2"))) void fuse_batch_avx2(std::uint16_t* codes, const std::uint32_t* slots, const float* a,
                                                    std::size_t n, float scale, float floor) {
  for (std::size_t i = 0; i < n; ++i)
    fuse<kFusedClasses>(codes + std::size_t{slots[i]} * kFusedClasses, a + i * kFusedClasses, scale, floor);
}
#endif

bool detect_avx2() {
#ifdef EDGESCENE_FUSION_AVX2
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

const bool kUseAvx2 = detect_avx2();

}  // namespace

void fuse_likelihood_product_baseline(std::uint16_t* code, const float* a, float code_scale, float log_floor) {
  fuse<kFusedClasses>(code, a, code_scale, log_floor);
}

void fuse_likelihood_products(std::uint16_t* codes, const std::uint32_t* slots, const float* a, std::size_t n,
                              float code_scale, float log_floor) {
#ifdef EDGESCENE_FUSION_AVX2
  if (kUseAvx2) return fuse_batch_avx2(codes, slots, a, n, code_scale, log_floor);
#endif
  for (std::size_t i = 0; i < n; ++i)
    fuse<kFusedClasses>(codes + std::size_t{slots[i]} * kFusedClasses, a + i * kFusedClasses, code_scale, log_floor);
}

bool class_fusion_uses_avx2() { return kUseAvx2; }

}  // namespace edgescene::map
