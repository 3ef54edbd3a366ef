#pragma once
// The k-selection of the grid k-NN (grid_knn.cpp): the k smallest squared distances of a query, kept
// sorted, and the branch-free candidate compaction that feeds them. Inline: they run per candidate.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace edgescene::sensor::cloud::knn_detail {

inline constexpr int kMaxNeighbours = 63;
inline constexpr float kInf = std::numeric_limits<float>::infinity();

// The k smallest squared distances seen so far, ascending.
struct TopK {
  int k = 0, n = 0;
  std::array<float, kMaxNeighbours> d2{};
  float worst() const { return n < k ? kInf : d2[k - 1]; }
  void push(float v) {  // caller checked v < worst()
    int i = n < k ? n++ : k - 1;
    while (i > 0 && d2[i - 1] > v) {
      d2[i] = d2[i - 1];
      --i;
    }
    d2[i] = v;
  }
  // The k smallest of c[0 .. m), m ≥ k, ascending, without data-dependent branches: each value
  // ripples through the k slots (a slot keeps the smaller, passes the larger on). The outlier
  // filter's k = 9 has its own instance, whose slots stay in registers; its first k values only need
  // the slots filled so far (slot i is still +∞ for value i): 36 instead of 81 min/max pairs.
  template <int Kc>
  void ripple(const float* c, std::size_t m) {
    std::array<float, Kc> r;
    r.fill(kInf);
#pragma GCC unroll 9
    for (int i = 0; i < Kc; ++i) {
      float v = c[i];
#pragma GCC unroll 9
      for (int s = 0; s <= i; ++s) {
        const float lo = std::min(r[s], v);
        v = std::max(r[s], v);
        r[s] = lo;
      }
    }
    for (std::size_t i = Kc; i < m; ++i) {
      float v = c[i];
      for (int s = 0; s < Kc; ++s) {
        const float lo = std::min(r[s], v);
        v = std::max(r[s], v);
        r[s] = lo;
      }
    }
    std::copy(r.begin(), r.end(), d2.begin());
  }
  void select(const float* c, std::size_t m) {
    n = k;
    if (k == 9) return ripple<9>(c, m);
    std::fill(d2.begin(), d2.begin() + k, kInf);
    for (std::size_t i = 0; i < m; ++i) {
      float v = c[i];
      for (int s = 0; s < k; ++s) {
        const float lo = std::min(d2[s], v);
        v = std::max(d2[s], v);
        d2[s] = lo;
      }
    }
  }
  float mean_distance() const {  // ascending sum, as the KD-tree version (bit-identical)
    float s = 0;
    for (int i = 0; i < n; ++i) s += std::sqrt(d2[i]);
    return n ? s / n : 0.f;
  }
};

// Copies the values of d[0 .. n) below t to out (order kept) and returns their count, branch-free.
inline std::size_t compress(const float* __restrict d, std::size_t n, float t, float* __restrict out) {
  std::size_t m = 0;
#pragma GCC unroll 4
  for (std::size_t i = 0; i < n; ++i) {
    out[m] = d[i];
    m += d[i] < t;
  }
  return m;
}

}  // namespace edgescene::sensor::cloud::knn_detail
