#pragma once
// A top-down pose network: person boxes in, one JointHeatmaps per box out, all crops in one batch.
#include <vector>

#include "core/image.hpp"
#include "sensor/joint_heatmaps.hpp"

namespace edgescene::sensor {

class PoseEstimator {
 public:
  virtual ~PoseEstimator() = default;
  /// boxes: x0 y0 x1 y1 (px) of the persons; each is enlarged and fixed to the network's aspect
  /// before cropping. Returns heatmaps (with grid_to_image and box set) in the order of `boxes`.
  virtual std::vector<JointHeatmaps> estimate(const ImageU8& rgb, const std::vector<Eigen::Vector4d>& boxes) = 0;
};

}  // namespace edgescene::sensor
