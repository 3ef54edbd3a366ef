#pragma once
// GCC vector types for the map's fixed 16-class kernels (class fusion, per-point likelihood products).
// Written once in these types, a kernel is compiled to 4-wide SSE2 in the baseline build and to the same
// operations, in the same order, in an AVX2 copy, so both give identical bits; and values stay in
// registers where arrays of 16 floats were spilled or stalled on store forwarding (docs/decisions.md).
#include <cstring>

namespace edgescene::map::simd {

using V4 =
    float __attribute__((vector_size(16)));  // (no 8-wide type: passing one by value is ABI-dependent without AVX)

[[gnu::always_inline]] inline V4 load4(const float* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store4(float* p, V4 v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline V4 splat4(float x) { return V4{x, x, x, x}; }
/// Lane-wise maximum / minimum in the form that maps to one max/min instruction (NaN in a gives b).
[[gnu::always_inline]] inline V4 max4(V4 a, V4 b) { return a > b ? a : b; }
[[gnu::always_inline]] inline V4 min4(V4 a, V4 b) { return a < b ? a : b; }

/// Horizontal reductions of 4 lanes by halving: (v0 ∘ v2) ∘ (v1 ∘ v3).
[[gnu::always_inline]] inline float hmax4(V4 v) {
  const V4 m2 = max4(v, __builtin_shufflevector(v, v, 2, 3, 2, 3));
  return max4(m2, __builtin_shufflevector(m2, m2, 1, 1, 1, 1))[0];
}
[[gnu::always_inline]] inline float hsum4(V4 v) {
  const V4 s2 = v + __builtin_shufflevector(v, v, 2, 3, 2, 3);
  return (s2 + __builtin_shufflevector(s2, s2, 1, 1, 1, 1))[0];
}

/// Reductions over 16 floats by halving (x[i] ∘ x[i + w], w = 8, 4, 2, 1): the tree is fixed by the
/// source, not by the vector width. With x = [a0 a1 a2 a3] in 4-lane blocks, w = 8 is a0 ∘ a2 and
/// a1 ∘ a3, w = 4 combines those two, and the last two levels are hmax4 / hsum4.
[[gnu::always_inline]] inline float halving_max16(const float* x) {
  return hmax4(max4(max4(load4(x), load4(x + 8)), max4(load4(x + 4), load4(x + 12))));
}
[[gnu::always_inline]] inline float halving_sum16(const float* x) {
  return hsum4((load4(x) + load4(x + 8)) + (load4(x + 4) + load4(x + 12)));
}

}  // namespace edgescene::map::simd
