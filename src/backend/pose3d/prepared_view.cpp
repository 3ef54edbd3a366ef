#include "backend/pose3d/prepared_view.hpp"

#include <Eigen/LU>
#include <cmath>

#include "backend/pose3d/keypoint_undistortion.hpp"

namespace edgescene::pose3d {

namespace {
bool finite(const Keypoint2D& k) {
  return std::isfinite(k.px.x()) && std::isfinite(k.px.y()) && std::isfinite(k.conf) && k.cov.allFinite();
}

void derive_midpoint(PreparedPerson& p, int target, int a, int b) {
  PreparedJoint& t = p.joints[target];
  const PreparedJoint& ja = p.joints[a];
  const PreparedJoint& jb = p.joints[b];
  if (t.conf > 0 || ja.conf <= 0 || jb.conf <= 0) return;
  t.xn = 0.5 * (ja.xn + jb.xn);
  t.cov = 0.25 * (ja.cov + jb.cov);
  t.conf = std::min(ja.conf, jb.conf);
  if (ja.depth > 0 && jb.depth > 0) {
    t.depth = 0.5 * (ja.depth + jb.depth);
    t.depth_sigma = std::max(ja.depth_sigma, jb.depth_sigma);
  }
}
}  // namespace

PreparedView prepare_view(const PoseView& view, const Camera& camera, int camera_index, const PrepareOptions& options) {
  PreparedView out;
  out.camera = camera_index;
  out.persons.reserve(view.persons.size());
  const Eigen::Matrix3d K_inverse = camera.K().inverse();  // once per view, not per detection
  for (std::size_t i = 0; i < view.persons.size(); ++i) {
    const Person2D& person = view.persons[i];
    PreparedPerson& p = out.persons.emplace_back();  // in place (reserved): no copy of a kept one
    p.source_index = static_cast<int>(i);
    // The usable keypoints normalised all at once (keypoint_undistortion.hpp: Camera::normalize's bits).
    KeypointBatch batch;
    for (int j = 0; j < kNumJoints; ++j) {
      const Keypoint2D& k = person.keypoints[j];
      batch.use[j] = finite(k) && !k.occluded && !(k.conf < options.min_joint_conf);
      batch.u[j] = batch.use[j] ? k.px.x() : 0.0;
      batch.v[j] = batch.use[j] ? k.px.y() : 0.0;
    }
    normalize_keypoints(camera, K_inverse, &batch);
    for (int j = 0; j < kNumJoints; ++j) {
      const Keypoint2D& k = person.keypoints[j];
      if (!batch.use[j]) continue;
      PreparedJoint& pj = p.joints[j];
      Eigen::Matrix2d J;
      pj.xn = Eigen::Vector2d(batch.x[j], batch.y[j]);
      J(0, 0) = batch.j00[j], J(0, 1) = batch.j01[j], J(1, 0) = batch.j10[j], J(1, 1) = batch.j11[j];
      // A floor of (0.5 px)² keeps a zero or degenerate sensor covariance invertible.
      pj.cov = J * (k.cov + 0.25 * Eigen::Matrix2d::Identity()) * J.transpose();
      pj.conf = k.conf;
      if (k.depth > 0 && std::isfinite(k.depth) && std::isfinite(k.depth_sigma)) {
        pj.depth = k.depth;
        pj.depth_sigma = k.depth_sigma;
      }
    }
    if (options.derive_neck_midhip) {
      derive_midpoint(p, kNeck, kLShoulder, kRShoulder);
      derive_midpoint(p, kMidHip, kLHip, kRHip);
    }
    double sum = 0;
    for (const auto& j : p.joints)
      if (j.conf > 0) {
        ++p.num_valid;
        sum += j.conf;
      }
    if (p.num_valid < options.min_valid_joints) {
      out.persons.pop_back();
      continue;
    }
    p.score = sum / p.num_valid;
  }
  return out;
}

}  // namespace edgescene::pose3d
