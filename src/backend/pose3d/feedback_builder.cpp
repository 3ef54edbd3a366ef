#include "backend/pose3d/feedback_builder.hpp"

#include <limits>

namespace edgescene::pose3d {

Feedback build_feedback(const std::vector<Person3D>& predicted, const Camera& camera, Stamp sensor_stamp, double delay,
                        const OcclusionQuery& occlusion, const FeedbackOptions& o) {
  Feedback fb;
  fb.camera_id = camera.id;
  fb.sensor_stamp = sensor_stamp;
  fb.predicted_delay = delay;
  const Eigen::Vector3d center = camera.center();
  for (const Person3D& p : predicted) {
    FeedbackPerson fp;
    fp.track_id = p.id;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int j = 0; j < kNumJoints; ++j) {
      const Joint3D& J = p.joints[j];
      if (!J.valid()) continue;
      const Eigen::Vector3d Xc = camera.to_camera(J.pos);
      if (Xc.z() < o.min_depth) continue;
      Eigen::Matrix<double, 2, 3> Jp;
      const Eigen::Vector2d px = camera.project_camera(Xc, &Jp);
      if (!camera.in_image(px, o.image_margin)) continue;
      FeedbackJoint& f = fp.joints[j];
      f.px = px;
      f.cov = Jp * J.cov * Jp.transpose();
      f.score = J.conf;
      f.occluded = occlusion && occlusion(center, J.pos);
      lo = lo.cwiseMin(px);
      hi = hi.cwiseMax(px);
    }
    if (fp.num_valid() == 0) continue;
    fp.box = Eigen::Vector4d(lo.x(), lo.y(), hi.x(), hi.y());
    fb.persons.push_back(fp);
  }
  return fb;
}

}  // namespace edgescene::pose3d
