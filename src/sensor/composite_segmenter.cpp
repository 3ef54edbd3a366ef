#include "sensor/composite_segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/semantic_classes.hpp"

namespace edgescene::sensor {

CompositeSegmenter::CompositeSegmenter(const Eigen::Matrix3d& K, const Eigen::Isometry3d& T, double floor_z,
                                       CompositeSegmenterOptions options)
    : K_(K), T_world_camera_(T), floor_z_(floor_z), options_(options) {
  if (options_.stride < 1 || options_.normal_step < 1)
    throw std::invalid_argument("CompositeSegmenter: stride and normal_step must be ≥ 1");
}

ClassLogits CompositeSegmenter::segment(const SensorFrame& frame, const Detections& detections) {
  const CompositeSegmenterOptions& o = options_;
  const DepthImage& depth = frame.depth;
  const bool has_depth = !depth.empty() && depth.consistent() && depth.channels == 1;
  const int IW = frame.rgb.empty() ? depth.width : frame.rgb.width;
  const int IH = frame.rgb.empty() ? depth.height : frame.rgb.height;
  if (IW <= 0 || IH <= 0) throw std::invalid_argument("CompositeSegmenter: frame has neither an image nor depth");
  ClassLogits L;
  L.num_classes = semantic::kNumClasses;
  L.width = (IW + o.stride - 1) / o.stride;
  L.height = (IH + o.stride - 1) / o.stride;
  L.image_width = IW;
  L.image_height = IH;
  L.data.assign(std::size_t(L.num_classes) * L.width * L.height, 0.f);
  auto add = [&](int c, int gx, int gy, float v) { L.plane(c)[std::size_t(gy) * L.width + gx] += v; };
  // Cell (gx, gy) covers image px centre u = (gx + 0.5) · IW / W − 0.5 (ClassLogits' mapping).
  auto cell_u = [&](int gx) { return (gx + 0.5) * IW / L.width - 0.5; };
  auto cell_v = [&](int gy) { return (gy + 0.5) * IH / L.height - 0.5; };

  if (has_depth) {
    // Depth pixels per colour pixel; K scaled to the depth image (pixel centres kept).
    const double sx = double(depth.width) / IW, sy = double(depth.height) / IH;
    const double fx = K_(0, 0) * sx, fy = K_(1, 1) * sy;
    const double cx = (K_(0, 2) + 0.5) * sx - 0.5, cy = (K_(1, 2) + 0.5) * sy - 0.5;
    auto point = [&](int x, int y, Eigen::Vector3d& p) {
      if (x < 0 || y < 0 || x >= depth.width || y >= depth.height) return false;
      const float z = depth.at(x, y);
      if (!(z > 0.1f && z < 20.f)) return false;  // also NaN
      p = Eigen::Vector3d((x - cx) / fx * z, (y - cy) / fy * z, z);
      return true;
    };
    const Eigen::Matrix3d R = T_world_camera_.linear();
    const int s = o.normal_step;
    for (int gy = 0; gy < L.height; ++gy)
      for (int gx = 0; gx < L.width; ++gx) {
        const int x = std::clamp(int(std::lround((cell_u(gx) + 0.5) * sx - 0.5)), 0, depth.width - 1);
        const int y = std::clamp(int(std::lround((cell_v(gy) + 0.5) * sy - 0.5)), 0, depth.height - 1);
        Eigen::Vector3d p, l, r, u, d;
        if (!point(x, y, p)) continue;
        const double height = (T_world_camera_ * p).z() - floor_z_;
        double up = 0;  // n·up of the surface normal (world z), when it can be estimated
        bool has_normal = point(x - s, y, l) && point(x + s, y, r) && point(x, y - s, u) && point(x, y + s, d);
        if (has_normal) {
          Eigen::Vector3d n = (r - l).cross(d - u);
          const double len = n.norm();
          has_normal = len > 0 && std::isfinite(len);
          if (has_normal) {
            n /= len;
            if (n.dot(p) > 0) n = -n;  // face the camera
            up = (R * n).z();
          }
        }
        if (has_normal) {
          if (std::abs(height) < o.floor_band && up > o.floor_normal_cos)
            add(semantic::kFloor, gx, gy, o.strong);
          else if (height > o.ceiling_min_height && up < -o.floor_normal_cos)
            add(semantic::kCeiling, gx, gy, o.strong);
          else if (std::abs(up) < o.wall_normal_cos && height > o.wall_min_height)
            add(semantic::kWall, gx, gy, o.weak);
        } else if (std::abs(height) < o.floor_band_no_normal) {
          add(semantic::kFloor, gx, gy, o.weak);
        }
      }
  }
  // Boxes: their class inside, weighted by the score (the cloud's detection fusion then keeps only the
  // object's own cluster; here the geometric floor/wall cues stay stronger than a box's interior).
  for (const Detection& det : detections) {
    if (det.cls < 0 || det.cls >= L.num_classes || det.score < o.box_score_min) continue;
    const int gx0 = std::max(0, int(std::ceil((det.box[0] + 0.5) * L.width / IW - 0.5)));
    const int gy0 = std::max(0, int(std::ceil((det.box[1] + 0.5) * L.height / IH - 0.5)));
    const int gx1 = std::min(L.width - 1, int(std::floor((det.box[2] + 0.5) * L.width / IW - 0.5)));
    const int gy1 = std::min(L.height - 1, int(std::floor((det.box[3] + 0.5) * L.height / IH - 0.5)));
    const float v = o.weak * static_cast<float>(std::min(1.0, det.score)) * (det.cls == semantic::kPerson ? 2.f : 1.f);
    for (int gy = gy0; gy <= gy1; ++gy)
      for (int gx = gx0; gx <= gx1; ++gx) add(det.cls, gx, gy, v);
  }
  return L;
}

}  // namespace edgescene::sensor
