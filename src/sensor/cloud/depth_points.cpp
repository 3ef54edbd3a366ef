#include "sensor/cloud/depth_points.hpp"

#include <cmath>
#include <stdexcept>

namespace edgescene::sensor::cloud {

DepthPoints depth_to_points(const DepthImage& depth, const Eigen::Matrix3d& K, const DepthPointsOptions& o) {
  if (!depth.consistent() || depth.channels != 1) throw std::invalid_argument("depth_to_points: malformed depth image");
  DepthPoints out;
  out.points.reserve(depth.data.size());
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
      out.points.emplace_back((static_cast<float>(u) - cx) * ifx * z, yn * z, z);
    }
  }
  return out;
}

}  // namespace edgescene::sensor::cloud
