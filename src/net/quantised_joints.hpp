#pragma once
// The quantised joint records of the wire format (Keypoint25DQ, FeedbackJoint25DQ: 16 B / 12 B instead
// of 36 B / 28 B). Each value is quantised and checked: a person whose values do not fit (pixels beyond
// ±4096 px, a covariance beyond float16 or no longer positive definite after rounding, depth beyond
// 65 m, conf outside [0, 1]) is sent with the float record instead, so the compact record never changes a
// message's meaning beyond its steps (bounds: kPixelStep / 2, float16's 2^-11 relative, 0.5 mm, 0.5/255).
// Internal to net: it needs the generated FlatBuffers header.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/feedback.hpp"
#include "core/person.hpp"
#include "messages_generated.h"

namespace edgescene::net {

inline constexpr double kPixelStep = 1.0 / 8;  ///< px per int16 step
inline constexpr double kMmStep = 1e-3;        ///< m per depth step

/// A keypoint or a feedback joint as its compact record; nullopt when a value does not fit.
std::optional<fb::Keypoint25DQ> quantise(const Keypoint2D& k);
std::optional<fb::FeedbackJoint25DQ> quantise(const FeedbackJoint& j);

/// A float16 (IEEE, as the records store covariances) back to float.
float from_half(std::uint16_t bits);

/// Every joint of a person quantised, or false when one does not fit (the person goes as floats).
template <class Q, class J, std::size_t N>
bool quantise_all(const std::array<J, N>& joints, std::vector<Q>& out) {
  out.clear();
  for (const J& j : joints) {
    const std::optional<Q> q = quantise(j);
    if (!q) return false;
    out.push_back(*q);
  }
  return true;
}

}  // namespace edgescene::net
