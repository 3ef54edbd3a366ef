#include "backend/pose3d/feedback_builder.hpp"

#include <limits>

#include "backend/pose3d/joint_projection.hpp"

namespace edgescene::pose3d {

Feedback build_feedback(const std::vector<Person3D>& predicted, const Camera& camera, Stamp sensor_stamp, double delay,
                        const OcclusionQuery& occlusion, const FeedbackOptions& o) {
  std::vector<JointArrays> arrays;
  arrays.reserve(predicted.size());
  for (const Person3D& p : predicted) arrays.emplace_back(p.joints);
  return build_feedback(predicted, arrays, camera, sensor_stamp, delay, occlusion, o);
}

Feedback build_feedback(const std::vector<Person3D>& predicted, const std::vector<JointArrays>& arrays,
                        const Camera& camera, Stamp sensor_stamp, double delay, const OcclusionQuery& occlusion,
                        const FeedbackOptions& o) {
  Feedback fb;
  fb.camera_id = camera.id;
  fb.sensor_stamp = sensor_stamp;
  fb.predicted_delay = delay;
  fb.persons.reserve(predicted.size());
  const Eigen::Vector3d center = camera.center();
  const bool query = static_cast<bool>(occlusion);
  const ProjectionConstants constants(camera);
  ProjectedJoints proj;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const Person3D& p = predicted[i];
    // All joints at once (joint_projection.hpp); the per-joint tests below pick the usable ones.
    project_joints(constants, arrays[i], &proj);
    FeedbackPerson& fp = fb.persons.emplace_back();
    fp.track_id = p.id;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    int valid = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      const Joint3D& J = p.joints[j];
      if (!J.valid() || proj.z[j] < o.min_depth) continue;
      const Eigen::Vector2d px(proj.u[j], proj.v[j]);
      if (!camera.in_image(px, o.image_margin)) continue;
      FeedbackJoint& f = fp.joints[j];
      f.px = px;
      f.cov(0, 0) = proj.c00[j], f.cov(0, 1) = proj.c01[j], f.cov(1, 0) = proj.c10[j], f.cov(1, 1) = proj.c11[j];
      f.score = J.conf;
      f.occluded = query && occlusion(center, J.pos);
      lo = lo.cwiseMin(px);
      hi = hi.cwiseMax(px);
      ++valid;  // f.valid(): J.conf > 0
    }
    if (valid == 0) {
      fb.persons.pop_back();
      continue;
    }
    fp.box = Eigen::Vector4d(lo.x(), lo.y(), hi.x(), hi.y());
  }
  return fb;
}

}  // namespace edgescene::pose3d
