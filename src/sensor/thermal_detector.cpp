#include "sensor/thermal_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "core/semantic_classes.hpp"

namespace edgescene::sensor {

Detections ThermalDetector::detect(const ImageU8& img) {
  if (img.empty() || !img.consistent() || img.channels != 1)
    throw std::invalid_argument("ThermalDetector: expected a non-empty 1-channel 8-bit image");
  const cv::Mat src(img.height, img.width, CV_8UC1, const_cast<std::uint8_t*>(img.data.data()));
  cv::Mat mask, labels, stats, centroids;
  cv::threshold(src, mask, options_.threshold - 1, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  Detections out;
  const double max_area = options_.max_area_fraction * img.width * img.height;
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(l, cv::CC_STAT_AREA);
    if (area < options_.min_area || area > max_area) continue;
    if (static_cast<double>(h) / w < options_.min_aspect) continue;
    Detection d;
    d.box << x, y, x + w, y + h;
    d.score = std::clamp(static_cast<double>(area) / (static_cast<double>(w) * h), 0.0, 1.0);
    d.cls = semantic::kPerson;
    d.coco_class = 0;
    d.source = DetectionSource::kThermal;
    out.push_back(d);
  }
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    return a.score != b.score ? a.score > b.score : a.box[0] < b.box[0];
  });
  return out;
}

namespace {

double median_depth(const DepthImage& d, const Eigen::Vector2d& px, const ThermalProjectionOptions& o) {
  const int cu = static_cast<int>(std::lround(px.x())), cv = static_cast<int>(std::lround(px.y()));
  std::vector<float> v;
  for (int y = std::max(0, cv - o.window_radius); y <= std::min(d.height - 1, cv + o.window_radius); ++y)
    for (int x = std::max(0, cu - o.window_radius); x <= std::min(d.width - 1, cu + o.window_radius); ++x) {
      const float z = d.at(x, y);
      if (std::isfinite(z) && z >= o.min_depth && z <= o.max_depth) v.push_back(z);
    }
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Eigen::Vector2d project(const Eigen::Matrix3d& K, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = K * p;
  return q.head<2>() / q.z();
}

}  // namespace

std::optional<Detection> project_thermal_box(const Detection& tb, const DepthImage& depth, const Eigen::Matrix3d& Kc,
                                             const ThermalCamera& th, const ThermalProjectionOptions& o) {
  if (depth.empty() || !depth.consistent()) return std::nullopt;
  const Eigen::Matrix3d Kti = th.K.inverse();
  auto ray = [&](double u, double v) { return Eigen::Vector3d(Kti * Eigen::Vector3d(u, v, 1)); };  // z = 1
  const Eigen::Vector3d rc = ray(0.5 * (tb.box[0] + tb.box[2]), 0.5 * (tb.box[1] + tb.box[3]));
  double z_th = o.initial_depth, z_col = 0;
  for (int it = 0; it < 3; ++it) {
    const Eigen::Vector3d pc = th.T_colour_thermal * (rc * z_th);
    if (pc.z() <= 0) return std::nullopt;
    z_col = median_depth(depth, project(Kc, pc), o);
    if (z_col <= 0) return std::nullopt;
    // Thermal-frame depth of the point at colour depth z_col along the ray (small baseline: nearly equal).
    const Eigen::Vector3d dir = th.T_colour_thermal.linear() * rc;
    const double s = (z_col - th.T_colour_thermal.translation().z()) / dir.z();
    z_th = s;
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (int c = 0; c < 4; ++c) {
    const double u = c & 1 ? tb.box[2] : tb.box[0], v = c & 2 ? tb.box[3] : tb.box[1];
    const Eigen::Vector3d pc = th.T_colour_thermal * (ray(u, v) * z_th);
    if (pc.z() <= 0) return std::nullopt;
    const Eigen::Vector2d px = project(Kc, pc);
    lo = lo.cwiseMin(px);
    hi = hi.cwiseMax(px);
  }
  Detection d = tb;
  d.box << lo.x(), lo.y(), hi.x(), hi.y();
  return d;
}

}  // namespace edgescene::sensor
