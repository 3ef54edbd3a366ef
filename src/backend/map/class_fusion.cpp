#include "backend/map/class_fusion.hpp"

#include <bit>

#include "backend/map/float_vectors.hpp"
#include "core/log_prob.hpp"

namespace edgescene::map {

namespace {

// Voxels fused together (fuse_group). AVX2 copy, 6 809 voxels: 30.7 ns per voxel one at a time, 26.0 in
// pairs, 19.9–22.4 by 4, 19.3 by 8 (micro-benchmark, docs/decisions.md). The SSE2 copy uses the same
// group, not measured separately (every CPU here has AVX2).
constexpr int kGroup = 8;

// fast_exp (core/log_prob.hpp) for x ≤ 0, bit for bit (compared on every float in [−100, 0]): only the
// lower clamp and one rounding branch are left, where the generic form spends a dozen compares and
// blends per vector. The fusion's exponents l − max(l) are never positive.
[[gnu::always_inline]] inline float exp_nonpositive(float x) {
  x = x > -87.f ? x : -87.f;
  const float k = static_cast<float>(static_cast<int>(x * 1.44269504f - 0.5f));
  const float r = x - k * 0.693145751953125f - k * 1.428606765330187e-6f;
  const float p = 1.f + r * (1.f + r * (0.5f + r * (1.f / 6 + r * (1.f / 24 + r * (1.f / 120)))));
  return p * std::bit_cast<float>(static_cast<std::uint32_t>(static_cast<int>(k) + 127) << 23);
}

// G voxels at once, stage by stage: each voxel is one long dependency chain (log → max → exp → sum →
// log → encode, ≈ 230 instructions), longer than the out-of-order window, so written one voxel after the
// other the CPU overlapped little of consecutive voxels' chains; interleaved in the source, it does.
// Every voxel gets the very same operations either way. always_inline: each wrapper below compiles this
// body for its own instruction set.
template <int N, int G>
[[gnu::always_inline]] inline void fuse_group(std::uint16_t* const* code, const float* a, float scale, float floor) {
  static_assert(N == 16, "the reductions are written for 16 classes");
  float l[G][N], e[G][N], m[G], lse[G];
  for (int g = 0; g < G; ++g)
#pragma omp simd
    for (int c = 0; c < N; ++c) {
      const float x = a[g * N + c];
      l[g][c] = static_cast<float>(code[g][c]) * scale + fast_log(x > kTiny ? x : kTiny);
    }
  // The reductions are trees in vector types (float_vectors.hpp): a recursive pairwise tree compiled to
  // 15 dependent scalar operations, and halving loops over an array stalled on store forwarding.
  for (int g = 0; g < G; ++g) m[g] = simd::halving_max16(l[g]);
  for (int g = 0; g < G; ++g)
#pragma omp simd
    for (int c = 0; c < N; ++c) e[g][c] = exp_nonpositive(l[g][c] - m[g]);
  for (int g = 0; g < G; ++g) lse[g] = m[g] + fast_log(simd::halving_sum16(e[g]));
  const float inv = 1.f / scale;
  for (int g = 0; g < G; ++g)
#pragma omp simd
    for (int c = 0; c < N; ++c) {
      // Clamped to [floor, 0] in the max/min form, one instruction each (a NaN would become the floor).
      float x = l[g][c] - lse[g];
      x = x > floor ? x : floor;
      x = x < 0.f ? x : 0.f;
      code[g][c] = static_cast<std::uint16_t>(x * inv + 0.5f);
    }
}

template <int N, int G>
[[gnu::always_inline]] inline void fuse_batch(std::uint16_t* codes, const std::uint32_t* slots, const float* a,
                                              std::size_t n, float scale, float floor) {
  std::size_t i = 0;
  for (; i + G <= n; i += G) {
    std::uint16_t* c[G];
    for (int g = 0; g < G; ++g) c[g] = codes + std::size_t{slots[i + g]} * N;
    fuse_group<N, G>(c, a + i * N, scale, floor);
  }
  for (; i < n; ++i) {
    std::uint16_t* c[1] = {codes + std::size_t{slots[i]} * N};
    fuse_group<N, 1>(c, a + i * N, scale, floor);
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define EDGESCENE_FUSION_AVX2 1
__attribute__((target("avx2"))) void fuse_batch_avx2(std::uint16_t* codes, const std::uint32_t* slots, const float* a,
                                                     std::size_t n, float scale, float floor) {
  fuse_batch<kFusedClasses, kGroup>(codes, slots, a, n, scale, floor);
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
  std::uint16_t* c[1] = {code};
  fuse_group<kFusedClasses, 1>(c, a, code_scale, log_floor);
}

void fuse_likelihood_products(std::uint16_t* codes, const std::uint32_t* slots, const float* a, std::size_t n,
                              float code_scale, float log_floor) {
#ifdef EDGESCENE_FUSION_AVX2
  if (kUseAvx2) return fuse_batch_avx2(codes, slots, a, n, code_scale, log_floor);
#endif
  fuse_batch<kFusedClasses, kGroup>(codes, slots, a, n, code_scale, log_floor);
}

bool class_fusion_uses_avx2() { return kUseAvx2; }

}  // namespace edgescene::map
