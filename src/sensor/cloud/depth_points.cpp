#include "sensor/cloud/depth_points.hpp"

#include <cmath>
#include <stdexcept>

namespace edgescene::sensor::cloud {

DepthPoints depth_to_points(const DepthImage& depth, const Eigen::Matrix3d& K, const DepthPointsOptions& o) {
  if (!depth.consistent() || depth.channels != 1) throw std::invalid_argument("depth_to_points: malformed depth image");
  DepthPoints out;
  // Sized for every pixel and trimmed after: a plain store per point (emplace_back's capacity test and
  // Eigen's constructor were a third of this stage's instructions).
  out.points.resize(depth.data.size());
  Eigen::Vector3f* dst = out.points.data();
  const float ifx = static_cast<float>(1.0 / K(0, 0)), ify = static_cast<float>(1.0 / K(1, 1));
  const float cx = static_cast<float>(K(0, 2)), cy = static_cast<float>(K(1, 2));
  const float lo = static_cast<float>(o.min_depth), hi = static_cast<float>(o.max_depth);
  for (int v = 0; v < depth.height; ++v) {
    const float* row = depth.data.data() + std::size_t(v) * depth.width;
    const float yn = (static_cast<float>(v) - cy) * ify;
    for (int u = 0; u < depth.width; ++u) {
      const float z = row[u];
      if (!(z > lo && z < hi)) {  // also rejects NaN
        ++out.invalid;
        continue;
      }
      *dst++ = Eigen::Vector3f((static_cast<float>(u) - cx) * ifx * z, yn * z, z);
    }
  }
  out.points.resize(static_cast<std::size_t>(dst - out.points.data()));
  return out;
}

}  // namespace edgescene::sensor::cloud
