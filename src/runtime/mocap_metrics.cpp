#include "runtime/mocap_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace edgescene::runtime {

double bone_cv(const TrackHistory& track) {
  double sum = 0;
  int bones = 0;
  for (auto [a, b] : kLimbBones) {
    double s = 0, s2 = 0;
    long n = 0;
    for (const auto& [k, joints] : track.frames)
      if (joints[a] && joints[b]) {
        const double l = (*joints[a] - *joints[b]).norm();
        s += l, s2 += l * l, ++n;
      }
    if (n < 2 || s <= 0) continue;
    const double mean = s / n;
    const double var = std::max(0.0, s2 / n - mean * mean);
    sum += std::sqrt(var) / mean;
    ++bones;
  }
  return bones ? sum / bones : std::numeric_limits<double>::quiet_NaN();
}

double max_pelvis_step(const TrackHistory& track) {
  double worst = 0;
  const Eigen::Vector3d* prev = nullptr;
  long prev_k = -2;
  for (const auto& [k, joints] : track.frames) {
    const auto& p = joints[kMidHip];
    if (p && prev && k == prev_k + 1) worst = std::max(worst, (*p - *prev).norm());
    prev = p ? &*p : nullptr;
    prev_k = k;
  }
  return worst;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t i =
      static_cast<std::size_t>(std::clamp(std::ceil(q * double(v.size())) - 1, 0.0, double(v.size() - 1)));
  return v[i];
}

}  // namespace edgescene::runtime
