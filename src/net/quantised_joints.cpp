#include "net/quantised_joints.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>  // Eigen::half: IEEE float16 conversions (round to nearest even)

namespace edgescene::net {

namespace {

std::optional<std::int16_t> q_px(double x) {
  const double q = std::round(x / kPixelStep);
  if (!(std::abs(q) <= 32767)) return std::nullopt;  // also NaN
  return static_cast<std::int16_t>(q);
}
std::optional<std::uint16_t> q_half(double x) {
  const Eigen::half h(static_cast<float>(x));
  if (!Eigen::numext::isfinite(h)) return std::nullopt;
  return Eigen::numext::bit_cast<std::uint16_t>(h);
}
// 0 stays 0 ("none"); a positive value never rounds to 0.
std::optional<std::uint16_t> q_mm(double m) {
  if (m == 0) return std::uint16_t{0};
  const double q = std::round(m / kMmStep);
  if (!(q >= 1 && q <= 65535)) return std::nullopt;
  return static_cast<std::uint16_t>(q);
}
// 0 stays 0 ("missing"); any value in (0, 1] sends ≥ 1.
std::optional<std::uint8_t> q_unit(double p) {
  if (p == 0) return std::uint8_t{0};
  if (!(p > 0 && p <= 1)) return std::nullopt;
  return static_cast<std::uint8_t>(std::max(1L, std::lround(p * 255)));
}
bool spd(double xx, double xy, double yy) { return xx > 0 && xx * yy - xy * xy > 0; }

struct HalfCov2 {
  std::uint16_t xx, xy, yy;
};
// The covariance as float16s; nullopt when one does not fit or a positive definite one would stop being so.
std::optional<HalfCov2> q_cov(const Eigen::Matrix2d& c) {
  const auto xx = q_half(c(0, 0)), xy = q_half(c(0, 1)), yy = q_half(c(1, 1));
  if (!xx || !xy || !yy) return std::nullopt;
  if (spd(c(0, 0), c(0, 1), c(1, 1)) && !spd(from_half(*xx), from_half(*xy), from_half(*yy))) return std::nullopt;
  return HalfCov2{*xx, *xy, *yy};
}

}  // namespace

float from_half(std::uint16_t bits) { return static_cast<float>(Eigen::numext::bit_cast<Eigen::half>(bits)); }

std::optional<fb::Keypoint25DQ> quantise(const Keypoint2D& k) {
  const auto x = q_px(k.px.x()), y = q_px(k.px.y());
  const auto cov = q_cov(k.cov);
  const auto d = q_mm(k.depth), ds = q_mm(k.depth_sigma);
  const auto c = q_unit(k.conf);
  if (!x || !y || !cov || !d || !ds || !c) return std::nullopt;
  return fb::Keypoint25DQ(*x, *y, cov->xx, cov->xy, cov->yy, *d, *ds, *c, k.occluded ? 1 : 0);
}

std::optional<fb::FeedbackJoint25DQ> quantise(const FeedbackJoint& j) {
  const auto x = q_px(j.px.x()), y = q_px(j.px.y());
  const auto cov = q_cov(j.cov);
  const auto s = q_unit(j.score);
  if (!x || !y || !cov || !s) return std::nullopt;
  return fb::FeedbackJoint25DQ(*x, *y, cov->xx, cov->xy, cov->yy, *s, j.occluded ? 1 : 0);
}

}  // namespace edgescene::net
