#include "sensor/keypoint_depth.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "sensor/detection.hpp"

namespace edgescene::sensor {

double keypoint_depth_sigma(double c, double c_person, const KeypointDepthOptions& o) {
  const double cc = c_person > 0 ? std::min(c, c / c_person) : c;
  return o.sigma_min + o.sigma_range / (1.0 + std::exp(-o.sigma_steepness * (o.sigma_midpoint - cc)));
}

double window_depth(const DepthImage& depth, double u, double v, double quantile, const KeypointDepthOptions& o) {
  if (depth.empty() || !depth.consistent() || !std::isfinite(u) || !std::isfinite(v)) return 0;
  const int cu = static_cast<int>(std::lround(u)), cv = static_cast<int>(std::lround(v));
  std::array<float, 121> vals;  // up to an 11×11 window without allocation
  const int r = std::clamp(o.window_radius, 0, 5);
  int n = 0;
  for (int y = std::max(0, cv - r); y <= std::min(depth.height - 1, cv + r); ++y)
    for (int x = std::max(0, cu - r); x <= std::min(depth.width - 1, cu + r); ++x) {
      const float d = depth.at(x, y, 0);
      if (std::isfinite(d) && d >= o.min_depth && d <= o.max_depth) vals[n++] = d;
    }
  if (n == 0) return 0;
  std::sort(vals.begin(), vals.begin() + n);
  const int idx = std::clamp(static_cast<int>(quantile * n), 0, n - 1);
  return vals[idx];
}

namespace {

// Reference torso depth (docs/reference/original-system.md §3.7): left/right sides first, then top/bottom, else the
// mean.
double torso_reference(const Person2D& p, const KeypointDepthOptions& o) {
  auto d = [&](int j) { return p.keypoints[j].depth > 0 ? p.keypoints[j].depth : 0.0; };
  auto mean2 = [](double a, double b) { return a > 0 && b > 0 ? 0.5 * (a + b) : (a > 0 ? a : b); };
  auto pick = [](double a, double b, double gap) { return std::abs(a - b) > gap ? std::max(a, b) : 0.5 * (a + b); };
  const double left = mean2(d(kLShoulder), d(kLHip)), right = mean2(d(kRShoulder), d(kRHip));
  if (left > 0 && right > 0) return pick(left, right, o.torso_lr_gap);
  const double top = mean2(d(kLShoulder), d(kRShoulder)), bottom = mean2(d(kLHip), d(kRHip));
  if (top > 0 && bottom > 0) return pick(top, bottom, o.torso_tb_gap);
  return top > 0 ? top : bottom;  // whatever torso joints exist (0 when none)
}

}  // namespace

int estimate_keypoint_depth(Person2D& person, const DepthImage& depth, const KeypointDepthOptions& o, double scale) {
  double c_sum = 0;
  int c_n = 0;
  for (int j = 0; j < kNumCocoJoints; ++j)
    if (person.keypoints[j].valid() && !person.keypoints[j].occluded) c_sum += person.keypoints[j].conf, ++c_n;
  const double c_person = c_n ? c_sum / c_n : 0;
  int filled = 0;
  for (int j = 0; j < kNumCocoJoints; ++j) {
    Keypoint2D& k = person.keypoints[j];
    k.depth = 0;
    k.depth_sigma = 0;
    if (!k.valid() || k.occluded) continue;
    const double q = (j == kLAnkle || j == kRAnkle) ? o.ankle_quantile : o.quantile;
    const double z = window_depth(depth, k.px.x() * scale, k.px.y() * scale, q, o);
    if (z <= 0) continue;
    k.depth = z;
    k.depth_sigma = keypoint_depth_sigma(k.conf, c_person, o);
    ++filled;
  }
  const double ref = torso_reference(person, o);
  if (ref > 0)
    for (int j = 0; j < kNumCocoJoints; ++j) {
      Keypoint2D& k = person.keypoints[j];
      if (k.depth > 0 && std::abs(k.depth - ref) > o.max_torso_deviation) {
        k.depth = ref;
        k.depth_sigma = o.deviation_sigma;
      }
    }
  return filled;
}

std::vector<bool> depth_eligible(const std::vector<Person2D>& persons, const KeypointDepthOptions& o) {
  std::vector<bool> ok(persons.size(), false);
  for (std::size_t i = 0; i < persons.size(); ++i) {
    const auto& p = persons[i];
    const bool visible = std::any_of(p.keypoints.begin(), p.keypoints.begin() + kNumCocoJoints,
                                     [](const Keypoint2D& k) { return k.valid() && !k.occluded; });
    ok[i] = visible && p.score > o.min_person_conf;
  }
  auto area = [](const Eigen::Vector4d& b) { return std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]); };
  for (std::size_t i = 0; i < persons.size(); ++i)
    for (std::size_t j = i + 1; j < persons.size(); ++j) {
      const double u = iou(persons[i].box, persons[j].box);
      if (u > o.overlap_min_iou && u <= o.overlap_max_iou)
        ok[area(persons[i].box) < area(persons[j].box) ? i : j] = false;
    }
  return ok;
}

int estimate_keypoint_depths(std::vector<Person2D>& persons, const DepthImage& depth, const KeypointDepthOptions& o,
                             double scale) {
  const std::vector<bool> ok = depth_eligible(persons, o);
  int n = 0;
  for (std::size_t i = 0; i < persons.size(); ++i) {
    if (ok[i]) {
      n += estimate_keypoint_depth(persons[i], depth, o, scale);
    } else {
      for (auto& k : persons[i].keypoints) k.depth = 0, k.depth_sigma = 0;
    }
  }
  return n;
}

}  // namespace edgescene::sensor
