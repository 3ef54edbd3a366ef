#pragma once
// Bayesian class fusion in log form (paper eq. 1, "logarithmic form" of Bultmann et al. 2021).
//
// A class distribution is a vector of C log-probabilities. Fusion adds the log-likelihood of a new
// observation and renormalises with log-sum-exp. Every log-probability is floored, so a one-hot or
// all-zero input can never produce −∞ or NaN (the authors' bug, docs/reference/original-system.md §9 item 6), and a
// voxel can always be convinced by new evidence.
#include <bit>
#include <cstdint>
#include <span>

namespace edgescene {

/// Default floor on every log-probability: log(1e-4). With it a one-hot observation counts as a
/// likelihood ratio of 1e4, and a saturated voxel flips after ~3 observations at p = 0.7 (C = 16).
inline constexpr float kDefaultLogProbFloor = -9.2103404f;

/// Natural log for x > 0 (|error| < 2e-6 absolute on normal floats: far below the map's 1.4e-4
/// quantisation step). x ≤ 0, denormals and NaN must be
/// excluded by the caller. Inline and branch-free so that loops over classes vectorise.
inline float fast_log(float x) {
  // x = 2^k · m with m in [√½, √2), found with integer arithmetic only (no branches: vectorises).
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const std::int32_t k = static_cast<std::int32_t>(bits - 0x3f3504f3u) >> 23;
  const float m = std::bit_cast<float>(bits - (static_cast<std::uint32_t>(k) << 23));
  const float s = (m - 1.f) / (m + 1.f), s2 = s * s;           // log m = 2 atanh(s), |s| ≤ 0.172
  const float series = 1.f + s2 * (1.f / 3 + s2 * (1.f / 5));  // truncation error ≤ 2|s|⁷/7 ≈ 1.3e-6
  return 2.f * s * series + static_cast<float>(k) * 0.69314718f;
}

/// exp(x) for x in [−87, 88] (clamped outside), relative error < 4e-6. Inline and branch-free so that
/// loops over classes vectorise (std::exp does not, and dominates the per-voxel fusion otherwise).
inline float fast_exp(float x) {
  x = x < -87.f ? -87.f : (x > 88.f ? 88.f : x);
  const float k = static_cast<float>(static_cast<int>(x * 1.44269504f + (x >= 0 ? 0.5f : -0.5f)));
  const float r = x - k * 0.693145751953125f - k * 1.428606765330187e-6f;  // Cody–Waite: |r| ≤ ln2/2
  const float p = 1.f + r * (1.f + r * (0.5f + r * (1.f / 6 + r * (1.f / 24 + r * (1.f / 120)))));  // r⁶/720
  return p * std::bit_cast<float>(static_cast<std::uint32_t>(static_cast<int>(k) + 127) << 23);
}

/// log Σ exp(l_i), stable (max pulled out); −∞ for an empty span.
float log_sum_exp(std::span<const float> l);

/// out = max(floor, log(p / Σp)). Negative or non-finite p count as 0; an all-zero (or empty-sum)
/// input gives the uniform distribution.
void log_probs_from_probs(std::span<const float> p, std::span<float> out, float floor = kDefaultLogProbFloor);

/// Renormalises log-probabilities in place (l −= LSE(l)), then floors them. Non-finite entries are
/// treated as the floor; an all-non-finite vector becomes uniform.
void normalize_log_probs(std::span<float> l, float floor = kDefaultLogProbFloor);

/// Bayes' rule in log form: posterior ← normalise(posterior + log_likelihood), floored.
void fuse_log_probs(std::span<float> posterior, std::span<const float> log_likelihood,
                    float floor = kDefaultLogProbFloor);

/// Uniform distribution: every entry −log C.
void uniform_log_probs(std::span<float> out);

/// Index of the largest entry (the first on ties); −1 for an empty span.
int argmax(std::span<const float> v);

}  // namespace edgescene
