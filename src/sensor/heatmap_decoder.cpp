#include "sensor/heatmap_decoder.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace edgescene::sensor {

namespace {

/// Vertex of the parabola through (−1, a), (0, b), (1, c) in log space (a Gaussian's samples lie on
/// one), clamped to ±0.5; falls back to the plain parabola when a neighbour is not positive.
double sub_cell(double a, double b, double c) {
  double d = 0;
  if (a > 0 && b > 0 && c > 0) {
    const double la = std::log(a), lb = std::log(b), lc = std::log(c);
    const double den = la - 2 * lb + lc;
    if (den < 0) d = 0.5 * (la - lc) / den;
  } else {
    const double den = a - 2 * b + c;
    if (den < 0) d = 0.5 * (a - c) / den;
  }
  return std::clamp(d, -0.5, 0.5);
}

/// Newton step of the quadratic through the 3×3 log-heat neighbourhood (exact for a sampled, possibly
/// correlated Gaussian); per-axis parabolas at the border or when the log surface is not concave.
template <class At>
Eigen::Vector2d sub_cell_2d(const At& at, int px, int py, int width, int height) {
  if (px > 0 && px < width - 1 && py > 0 && py < height - 1) {
    double l[3][3];
    bool positive = true;
    for (int j = -1; j <= 1; ++j)
      for (int i = -1; i <= 1; ++i) {
        const double v = at(px + i, py + j);
        positive = positive && v > 0;
        l[j + 1][i + 1] = positive ? std::log(v) : 0.0;
      }
    if (positive) {
      const Eigen::Vector2d g(0.5 * (l[1][2] - l[1][0]), 0.5 * (l[2][1] - l[0][1]));
      Eigen::Matrix2d h;
      h(0, 0) = l[1][2] - 2 * l[1][1] + l[1][0];
      h(1, 1) = l[2][1] - 2 * l[1][1] + l[0][1];
      h(0, 1) = h(1, 0) = 0.25 * (l[2][2] - l[2][0] - l[0][2] + l[0][0]);
      const double det = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
      if (h(0, 0) < 0 && det > 0) {  // negative definite: a real maximum
        const Eigen::Vector2d step(-(h(1, 1) * g.x() - h(0, 1) * g.y()) / det,
                                   -(h(0, 0) * g.y() - h(1, 0) * g.x()) / det);
        if (step.cwiseAbs().maxCoeff() <= 1.0) return step;
      }
    }
  }
  const double dx = (px > 0 && px < width - 1) ? sub_cell(at(px - 1, py), at(px, py), at(px + 1, py)) : 0.0;
  const double dy = (py > 0 && py < height - 1) ? sub_cell(at(px, py - 1), at(px, py), at(px, py + 1)) : 0.0;
  return {dx, dy};
}

}  // namespace

GridPeak decode_plane(const float* heat, int width, int height, const Eigen::Vector2f& coarse, const float* offset_y,
                      const float* offset_x, const HeatmapDecoderOptions& options) {
  const bool weighted = std::isfinite(coarse.x()) && std::isfinite(coarse.y());
  int best = 0;
  double best_value = -std::numeric_limits<double>::infinity();
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double h = heat[y * width + x];
      const double v = weighted ? h / (std::hypot(x - coarse.x(), y - coarse.y()) + options.coarse_distance_bias) : h;
      if (v > best_value) {
        best_value = v;
        best = y * width + x;
      }
    }
  }
  const int px = best % width, py = best / width;
  GridPeak out;
  out.conf = heat[best];
  if (offset_y && offset_x) {
    out.pos = {px + offset_x[best], py + offset_y[best]};
  } else {
    auto at = [&](int x, int y) {
      return double(heat[std::clamp(y, 0, height - 1) * width + std::clamp(x, 0, width - 1)]);
    };
    out.pos = Eigen::Vector2d(px, py) + sub_cell_2d(at, px, py, width, height);
  }

  // Heat-weighted second moments about the refined peak in a window around the integer peak.
  // (The original divides by conf × nonzero count instead of Σw; we take the moments' intent.)
  const int r = std::max(1, options.cov_window);
  double sw = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = std::max(0, py - r); y <= std::min(height - 1, py + r); ++y) {
    for (int x = std::max(0, px - r); x <= std::min(width - 1, px + r); ++x) {
      const double w = heat[y * width + x];
      if (!(w >= options.cov_threshold)) continue;
      const double ex = x - out.pos.x(), ey = y - out.pos.y();
      sw += w;
      sxx += w * ex * ex;
      syy += w * ey * ey;
      sxy += w * ex * ey;
    }
  }
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  if (sw > 0) cov << sxx / sw, sxy / sw, sxy / sw, syy / sw;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const double floor2 = options.min_sigma_cells * options.min_sigma_cells;
  const Eigen::Vector2d lambda = eig.eigenvalues().cwiseMax(floor2);
  out.cov = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
  return out;
}

Person2D decode_heatmaps(const JointHeatmaps& hm, const HeatmapDecoderOptions& options) {
  if (hm.width <= 0 || hm.height <= 0 || !hm.consistent())
    throw std::invalid_argument("decode_heatmaps: heatmaps are empty or their sizes do not match the grid");
  const std::size_t plane = std::size_t(hm.width) * hm.height;
  const Eigen::Matrix2d lin = hm.grid_to_image.leftCols<2>();
  Person2D person;
  for (int k = 0; k < kCocoJoints; ++k) {
    const float* oy = hm.offsets.empty() ? nullptr : hm.offsets.data() + (2 * k) * plane;
    const float* ox = hm.offsets.empty() ? nullptr : hm.offsets.data() + (2 * k + 1) * plane;
    const GridPeak g = decode_plane(hm.joint(k), hm.width, hm.height, hm.coarse[k], oy, ox, options);
    Keypoint2D& kp = person.keypoints[k];
    kp.px = hm.grid_to_image * g.pos.homogeneous();
    kp.cov = lin * g.cov * lin.transpose();
    kp.conf = (std::isfinite(g.conf) && g.conf > options.min_confidence) ? g.conf : 0.0;
  }
  person.update_score_and_box();
  person.track_id = hm.track_id;
  return person;
}

}  // namespace edgescene::sensor
