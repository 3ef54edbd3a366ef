#include "core/log_prob.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace edgescene {

float log_sum_exp(std::span<const float> l) {
  if (l.empty()) return -std::numeric_limits<float>::infinity();
  const float m = *std::max_element(l.begin(), l.end());
  if (!std::isfinite(m)) return m;
  float s = 0;
  for (float x : l) s += std::exp(x - m);
  return m + std::log(s);
}

void uniform_log_probs(std::span<float> out) {
  const float u = out.empty() ? 0.f : -std::log(static_cast<float>(out.size()));
  std::fill(out.begin(), out.end(), u);
}

void log_probs_from_probs(std::span<const float> p, std::span<float> out, float floor) {
  const std::size_t n = std::min(p.size(), out.size());
  constexpr float kTiny = 1e-30f;  // below every sensible floor, above the denormals
  float sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += p[i] > 0.f && p[i] < 1e30f ? p[i] : 0.f;  // NaN fails both
  if (!(sum > kTiny) || !std::isfinite(sum)) {
    uniform_log_probs(out.first(n));
    return;
  }
  const float log_sum = fast_log(sum);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = p[i] > kTiny && p[i] < 1e30f ? p[i] : kTiny;
    out[i] = std::max(floor, fast_log(x) - log_sum);
  }
}

void normalize_log_probs(std::span<float> l, float floor) {
  if (l.empty()) return;
  float m = -std::numeric_limits<float>::infinity();
  bool any = false;
  for (float& x : l) {
    if (!std::isfinite(x))
      x = floor - 1.f;  // treated as "below the floor"
    else
      any = true;
    m = std::max(m, x);
  }
  if (!any) {
    uniform_log_probs(l);
    return;
  }
  float s = 0;
  for (float x : l) s += std::exp(x - m);
  const float lse = m + std::log(s);
  for (float& x : l) x = std::max(floor, x - lse);
}

void fuse_log_probs(std::span<float> posterior, std::span<const float> log_likelihood, float floor) {
  const std::size_t n = std::min(posterior.size(), log_likelihood.size());
  for (std::size_t i = 0; i < n; ++i) posterior[i] += log_likelihood[i];
  normalize_log_probs(posterior.first(n), floor);
}

int argmax(std::span<const float> v) {
  if (v.empty()) return -1;
  return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
}

}  // namespace edgescene
