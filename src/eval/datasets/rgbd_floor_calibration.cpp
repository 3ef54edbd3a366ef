#include "eval/datasets/rgbd_floor_calibration.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "eval/datasets/rgbd_labels.hpp"

namespace edgescene::eval {

FloorCalibration calibrate_floor(const RgbdSequence& all, std::size_t max_frames) {
  if (all.T_world_camera.size() != all.depth_files.size() || all.depth_files.empty())
    throw std::invalid_argument("calibrate_floor: " + all.dir.string() +
                                " has no camera pose per depth image (pose.txt)");
  RgbdSequence seq = all;
  if (max_frames > 0 && all.depth_files.size() > max_frames) {
    seq.depth_files.clear();
    seq.T_world_camera.clear();
    for (std::size_t k = 0; k < max_frames; ++k) {
      const std::size_t i = k * (all.depth_files.size() - 1) / (max_frames - 1 > 0 ? max_frames - 1 : 1);
      seq.depth_files.push_back(all.depth_files[i]);
      seq.T_world_camera.push_back(all.T_world_camera[i]);
    }
  }
  Eigen::Vector3d up = estimate_up(seq).normalized();
  double h = estimate_floor_height(seq, up);
  const RgbdIntrinsics& I = seq.intrinsics;
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t f = 0; f < seq.depth_files.size(); ++f) {
    const DepthImage raw = read_depth_image(seq.depth_files[f]);
    for (int v = 0; v < raw.height; v += 4)
      for (int u = 0; u < raw.width; u += 4) {
        const double z = raw.raw[std::size_t(v) * raw.width + u] * I.depth_scale;
        if (z > 0.3 && z < 12)
          pts.push_back(seq.T_world_camera[f] * Eigen::Vector3d((u - I.cx) / I.fx * z, (v - I.cy) / I.fy * z, z));
      }
  }
  FloorCalibration out;
  for (double band : {0.25, 0.10, 0.05, 0.03, 0.03}) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    std::size_t n = 0;
    for (const auto& p : pts)
      if (std::abs(up.dot(p) - h) < band) mean += p, S += p * p.transpose(), ++n;
    if (n < 100) break;
    mean /= double(n);
    S = S / double(n) - mean * mean.transpose();
    Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors().col(0);
    if (normal.dot(up) < 0) normal = -normal;
    if (normal.dot(up) < std::cos(0.5)) break;  // not the floor any more: keep the previous estimate
    up = normal;
    h = up.dot(mean);
    out.inliers = n;
    out.refined = true;
  }
  out.align.linear() = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.align.translation() = Eigen::Vector3d(0, 0, -h);
  return out;
}

}  // namespace edgescene::eval
