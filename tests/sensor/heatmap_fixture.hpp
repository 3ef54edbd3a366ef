#pragma once
// Synthetic JointHeatmaps for sensor tests: Gaussian blobs at chosen image pixels in a crop's grid.
#include <cmath>

#include "sensor/joint_heatmaps.hpp"

namespace edgescene::sensor::test {

/// A 48×48 grid covering `box` (x0 y0 x1 y1, px), square cells; no joint has heat.
inline JointHeatmaps empty_heatmaps(const Eigen::Vector4d& box) {
  JointHeatmaps h;
  h.width = h.height = 48;
  h.heat.assign(std::size_t(kCocoJoints) * 48 * 48, 0.f);
  const double s = std::max(box[2] - box[0], box[3] - box[1]) / 48.0;
  const double cx = 0.5 * (box[0] + box[2]), cy = 0.5 * (box[1] + box[3]);
  h.grid_to_image << s, 0, cx - 24 * s + 0.5 * s, 0, s, cy - 24 * s + 0.5 * s;
  h.box = box;
  h.box_score = 0.9;
  return h;
}

/// Adds a blob of `peak` and σ = `sigma_cells` for joint k centred at image pixel px.
inline void add_blob(JointHeatmaps& h, int k, const Eigen::Vector2d& px, double peak, double sigma_cells = 1.2) {
  const Eigen::Matrix2d A = h.grid_to_image.leftCols<2>();
  const Eigen::Vector2d g = A.inverse() * (px - h.grid_to_image.col(2));
  float* p = h.joint(k);
  for (int y = 0; y < h.height; ++y)
    for (int x = 0; x < h.width; ++x) {
      const double d2 = (x - g.x()) * (x - g.x()) + (y - g.y()) * (y - g.y());
      p[y * h.width + x] =
          std::max(p[y * h.width + x], static_cast<float>(peak * std::exp(-0.5 * d2 / (sigma_cells * sigma_cells))));
    }
}

/// A standing person: 17 joints spread over the box, each with the given peak.
inline JointHeatmaps person_heatmaps(const Eigen::Vector4d& box, double peak = 0.8) {
  JointHeatmaps h = empty_heatmaps(box);
  const double w = box[2] - box[0], hh = box[3] - box[1];
  for (int k = 0; k < kCocoJoints; ++k) {
    const double side = (k == 0) ? 0.5 : (k % 2 ? 0.2 : 0.8);
    const double row = k == 0 ? 0.06 : k <= 4 ? 0.1 : 0.2 + 0.065 * (k - 5);
    add_blob(h, k, Eigen::Vector2d(box[0] + side * w, box[1] + row * hh), peak);
  }
  return h;
}

}  // namespace edgescene::sensor::test
