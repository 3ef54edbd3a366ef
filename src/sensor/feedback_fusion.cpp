#include "sensor/feedback_fusion.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/hungarian.hpp"
#include "sensor/detection.hpp"

namespace edgescene::sensor {

std::vector<int> associate_feedback(const std::vector<Eigen::Vector4d>& boxes, const Feedback& fb,
                                    const FeedbackFusionOptions& o) {
  std::vector<int> out(boxes.size(), -1);
  if (boxes.empty() || fb.persons.empty()) return out;
  Eigen::MatrixXd cost(boxes.size(), fb.persons.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = 0; j < fb.persons.size(); ++j) cost(i, j) = 1.0 - iou(boxes[i], fb.persons[j].box);
  const std::vector<int> a = solve_assignment(cost, 1.0 - o.min_iou);
  for (std::size_t i = 0; i < boxes.size(); ++i) out[i] = a[i];
  return out;
}

namespace {

// Calls fn(plane offset + pixel index, value) for every pixel of each valid feedback joint's window
// (3σ around its mean, clipped to the grid): the only pixels where its Gaussian is written; everywhere
// else the feedback heatmap is 0.
template <class Fn>
void for_each_feedback_pixel(const FeedbackPerson& p, const JointHeatmaps& g, const FeedbackFusionOptions& o, Fn&& fn) {
  const int W = g.width, H = g.height;
  const Eigen::Matrix2d A = g.grid_to_image.leftCols<2>();
  if (std::abs(A.determinant()) < 1e-12) return;
  const Eigen::Matrix2d Ai = A.inverse();
  const Eigen::Vector2d t = g.grid_to_image.col(2);
  for (int k = 0; k < kCocoJoints; ++k) {
    const FeedbackJoint& j = p.joints[k];
    if (!j.valid() || !j.px.allFinite() || !j.cov.allFinite()) continue;
    const Eigen::Vector2d mu = Ai * (j.px - t);
    const Eigen::Matrix2d S = Ai * j.cov * Ai.transpose() + o.sigma0 * o.sigma0 * Eigen::Matrix2d::Identity();
    const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S).eigenvalues().maxCoeff();
    const double smax = std::sqrt(lmax);
    const double peak = o.sigma0 / std::min(o.sigma_max, smax);
    const int r = static_cast<int>(std::ceil(3 * smax));
    const Eigen::Matrix2d Si = S.inverse();
    const int cx = static_cast<int>(std::lround(mu.x())), cy = static_cast<int>(std::lround(mu.y()));
    const std::size_t plane = std::size_t(k) * W * H;
    for (int y = std::max(0, cy - r); y <= std::min(H - 1, cy + r); ++y)
      for (int x = std::max(0, cx - r); x <= std::min(W - 1, cx + r); ++x) {
        const Eigen::Vector2d d(x - mu.x(), y - mu.y());
        fn(plane + std::size_t(y) * W + x, static_cast<float>(peak * std::exp(-0.5 * d.dot(Si * d))));
      }
  }
}

}  // namespace

std::vector<float> render_feedback_heatmaps(const FeedbackPerson& p, const JointHeatmaps& g,
                                            const FeedbackFusionOptions& o) {
  std::vector<float> F(std::size_t(kCocoJoints) * g.width * g.height, 0.f);
  for_each_feedback_pixel(p, g, o, [&F](std::size_t i, float v) { F[i] = v; });
  return F;
}

void fuse_feedback(JointHeatmaps& hm, const FeedbackPerson& p, const FeedbackFusionOptions& o) {
  // In place over the feedback's windows only: outside them F = 0 and H + a·0 + b·H·0 = H, so the
  // result is the one of fusing the whole rendered F (render_feedback_heatmaps), bit for bit, without
  // allocating, clearing and sweeping 17 planes per person (measured: docs/sensor.md).
  const float a = static_cast<float>(o.a()), b = static_cast<float>(o.b());
  const std::size_t n = std::min(hm.heat.size(), std::size_t(kCocoJoints) * hm.width * hm.height);
  for_each_feedback_pixel(p, hm, o, [&](std::size_t i, float f) {
    if (i < n) hm.heat[i] += a * f + b * hm.heat[i] * f;
  });
  hm.track_id = p.track_id;
}

int localise_on_own_heatmaps(Person2D& person, const JointHeatmaps& own, const HeatmapDecoderOptions& decoder) {
  if (own.width <= 0 || own.height <= 0 || !own.consistent()) return 0;
  const Eigen::Matrix2d A = own.grid_to_image.leftCols<2>();
  if (std::abs(A.determinant()) < 1e-12) return 0;
  const Eigen::Matrix2d Ai = A.inverse();
  const Eigen::Vector2d t = own.grid_to_image.col(2);
  const std::size_t plane = std::size_t(own.width) * own.height;
  int moved = 0;
  for (int k = 0; k < kCocoJoints; ++k) {
    Keypoint2D& kp = person.keypoints[k];
    if (!kp.valid() || !kp.px.allFinite()) continue;
    const Eigen::Vector2d fused = Ai * (kp.px - t);  // grid cells
    const float* oy = own.offsets.empty() ? nullptr : own.offsets.data() + (2 * k) * plane;
    const float* ox = own.offsets.empty() ? nullptr : own.offsets.data() + (2 * k + 1) * plane;
    // The own peak nearest the fused one (the decoder's distance-weighted argmax around it).
    const GridPeak g = decode_plane(own.joint(k), own.width, own.height, fused.cast<float>(), oy, ox, decoder);
    if (!(g.conf > decoder.min_confidence) || !g.pos.allFinite()) continue;
    const int cx = static_cast<int>(std::lround(fused.x())), cy = static_cast<int>(std::lround(fused.y()));
    if (cx < 0 || cy < 0 || cx >= own.width || cy >= own.height) continue;
    if (own.joint(k)[std::size_t(cy) * own.width + cx] < 0.5 * g.conf) continue;  // not on that blob
    kp.px = own.grid_to_image * g.pos.homogeneous();
    kp.cov = A * g.cov * A.transpose();
    ++moved;
  }
  return moved;
}

int apply_occlusion(Person2D& person, const FeedbackPerson& fb) {
  int n = 0;
  for (int k = 0; k < kCocoJoints; ++k) {
    const FeedbackJoint& j = fb.joints[k];
    if (!j.valid() || !j.occluded) continue;
    Keypoint2D& kp = person.keypoints[k];
    kp.px = j.px;
    kp.cov = j.cov;
    kp.conf = j.score;
    kp.occluded = true;
    kp.depth = 0;
    kp.depth_sigma = 0;
    ++n;
  }
  if (n) person.track_id = fb.track_id;
  return n;
}

bool mostly_occluded(const FeedbackPerson& p, const FeedbackFusionOptions& o) {
  const int v = p.num_valid();
  return v > 0 && static_cast<double>(p.num_occluded()) / v > o.occluded_person_fraction;
}

Person2D occluded_person(const FeedbackPerson& fb) {
  Person2D p;
  for (int k = 0; k < kCocoJoints; ++k) {
    const FeedbackJoint& j = fb.joints[k];
    if (!j.valid()) continue;
    p.keypoints[k].px = j.px;
    p.keypoints[k].cov = j.cov;
    p.keypoints[k].conf = j.score;
    p.keypoints[k].occluded = true;
  }
  p.update_score_and_box();
  p.score = 0;
  p.track_id = fb.track_id;
  return p;
}

double visible_score(const Person2D& p) {
  double s = 0;
  int n = 0;
  for (int k = 0; k < kCocoJoints; ++k)
    if (p.keypoints[k].valid() && !p.keypoints[k].occluded) s += p.keypoints[k].conf, ++n;
  return n ? s / n : 0;
}

}  // namespace edgescene::sensor
