#pragma once
// The top-down pose network's output for one person crop, at the heatmap stage: this is where the
// simulator's perception model hands over to the real sensor code (decoding, feedback fusion, 2.5D).
#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

#include "core/person.hpp"

namespace edgescene::sensor {

constexpr int kCocoJoints = 17;  ///< COCO-17, the first 17 slots of core `Joint`

struct JointHeatmaps {
  int width = 48, height = 48;  ///< grid (MoveNet Lightning: 48 × 48, Thunder: 64 × 64)
  /// kCocoJoints × height × width, joint-major then row-major; values are confidences in 0..1.
  std::vector<float> heat;
  /// Optional sub-cell offsets (MoveNet's offset head), 2·kCocoJoints × height × width: (dy, dx) per
  /// joint, in grid cells. Empty when the producer has none (the simulator): decoding then refines the
  /// peak from the heatmap alone.
  std::vector<float> offsets;
  /// Optional coarse joint locations in grid cells (x, y) (MoveNet's centre + regression): decoding
  /// weights the heatmap by 1 / (distance + 1.8) around them. NaN = none.
  std::array<Eigen::Vector2f, kCocoJoints> coarse{};
  /// Grid cell centre (gx, gy) → colour-image pixel: px = A · [gx, gy, 1]ᵀ.
  Eigen::Matrix<double, 2, 3> grid_to_image = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Vector4d box = Eigen::Vector4d::Zero();  ///< the crop's source box (image px)
  double box_score = 0;                           ///< its detector score
  int track_id = -1;                              ///< from associated feedback, if any

  JointHeatmaps() { coarse.fill(Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN())); }
  bool consistent() const {
    return heat.size() == std::size_t(kCocoJoints) * width * height &&
           (offsets.empty() || offsets.size() == 2 * heat.size());
  }
  float* joint(int k) { return heat.data() + std::size_t(k) * width * height; }
  const float* joint(int k) const { return heat.data() + std::size_t(k) * width * height; }
};

}  // namespace edgescene::sensor
