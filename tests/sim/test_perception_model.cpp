#include <gtest/gtest.h>

#include <cmath>

#include "core/semantic_classes.hpp"
#include "sim/perception_model.hpp"

namespace edgescene::sim {
namespace {

Camera front_camera() {
  Eigen::Matrix3d K;
  K << 424, 0, 423.5, 0, 424, 239.5, 0, 0, 1;
  return Camera("c", CameraKind::kRgb, {848, 480}, K, Distortion{}, Eigen::Isometry3d::Identity());
}

// A person 5 m in front of the camera, 17 joints spread over ~200 px.
PersonInView upright_person() {
  PersonInView p;
  p.person = 0;
  p.distance = 5;
  for (int k = 0; k < sensor::kCocoJoints; ++k) {
    p.px[k] = {400 + 30 * ((k % 2) ? 1 : -1) * (k > 4), 140 + 12.0 * k};
    p.depth[k] = 5;
    p.vis[k] = JointVisibility::kVisible;
  }
  return p;
}

// Peak of one channel: the 3 × 3 weighted centroid around the maximum, in image px, and its value.
std::pair<Eigen::Vector2d, float> peak(const sensor::JointHeatmaps& h, int k) {
  const float* p = h.joint(k);
  int best = 0;
  for (int i = 1; i < h.width * h.height; ++i)
    if (p[i] > p[best]) best = i;
  const int bx = best % h.width, by = best / h.width;
  double sx = 0, sy = 0, sw = 0;
  for (int y = std::max(0, by - 2); y <= std::min(h.height - 1, by + 2); ++y)
    for (int x = std::max(0, bx - 2); x <= std::min(h.width - 1, bx + 2); ++x) {
      const double w = p[y * h.width + x];
      sx += w * x, sy += w * y, sw += w;
    }
  const Eigen::Vector2d g(sx / sw, sy / sw);
  return {h.grid_to_image * Eigen::Vector3d(g.x(), g.y(), 1), p[best]};
}

TEST(PerceptionModel, VisibleJointNoiseMatchesItsOptions) {
  PerceptionOptions o;
  o.miss_probability = 0;
  o.false_positive_rate = 0;
  o.joint_miss_probability = 0;
  o.swap_probability = 0;
  const Camera cam = front_camera();
  const PersonInView truth = upright_person();
  const double h = truth.px[16].y() - truth.px[0].y();
  const double expected = o.rel_sigma * h + o.sigma_px_per_m * truth.distance;  // 1.92 + 0.75 px
  double s2 = 0, amp_sum = 0;
  long n = 0;
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const PersonCrops c = perceive_persons(cam, {truth}, o, rng);
    ASSERT_EQ(c.crops.size(), 1u);
    ASSERT_TRUE(c.crops[0].consistent());
    EXPECT_EQ(c.labels[0], 0);
    for (int k = 0; k < sensor::kCocoJoints; ++k) {
      const auto [px, amp] = peak(c.crops[0], k);
      s2 += (px - truth.px[k]).squaredNorm();
      amp_sum += amp;
      ++n;
    }
  }
  const double sigma = std::sqrt(s2 / (2 * n));
  // The grid (≈ 5.5 px cells here) adds its own small quantisation error on top.
  EXPECT_NEAR(sigma, expected, 0.15 * expected);
  const double conf = o.conf_near + (truth.distance - o.near_m) / (o.far_m - o.near_m) * (o.conf_far - o.conf_near);
  EXPECT_LT(amp_sum / n, conf + 0.01);  // the sampled peak cell is at most the amplitude
  EXPECT_GT(amp_sum / n, 0.85 * conf);
}

TEST(PerceptionModel, OccludedJointsCollapseTowardTheVisibleSideWithModerateConfidence) {
  PerceptionOptions o;
  o.miss_probability = 0;
  o.false_positive_rate = 0;
  o.swap_probability = 0;
  const Camera cam = front_camera();
  PersonInView truth = upright_person();
  truth.vis[kLWrist] = JointVisibility::kOccluded;  // its mirror, the right wrist, stays visible
  truth.px[kLWrist] = truth.px[kRWrist] + Eigen::Vector2d(60, 0);
  std::mt19937_64 rng(9);
  double lambda_sum = 0;
  int n = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const PersonCrops c = perceive_persons(cam, {truth}, o, rng);
    const auto [px, amp] = peak(c.crops[0], kLWrist);
    const Eigen::Vector2d d = truth.px[kRWrist] - truth.px[kLWrist];
    const double lambda = (px - truth.px[kLWrist]).dot(d) / d.squaredNorm();
    EXPECT_GT(lambda, o.collapse_min - 0.2);
    EXPECT_LT(lambda, o.collapse_max + 0.2);
    lambda_sum += lambda;
    ++n;
    EXPECT_LE(amp, o.occluded_conf_max + 1e-6);
    EXPECT_GT(amp, 0.8 * o.occluded_conf_min);
  }
  EXPECT_NEAR(lambda_sum / n, 0.5 * (o.collapse_min + o.collapse_max), 0.04);
}

TEST(PerceptionModel, MissesFalsePositivesAndDetectionFollowVisibility) {
  PerceptionOptions o;
  o.false_positive_rate = 0.5;
  const Camera cam = front_camera();
  PersonInView truth = upright_person();
  std::mt19937_64 rng(11);
  long detected = 0, fps = 0, missed_joints = 0, joints = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    const PersonCrops c = perceive_persons(cam, {truth}, o, rng);
    for (std::size_t i = 0; i < c.crops.size(); ++i) {
      if (c.labels[i] < 0) {
        ++fps;
        continue;
      }
      ++detected;
      for (int k = 0; k < sensor::kCocoJoints; ++k, ++joints) missed_joints += peak(c.crops[i], k).second < 0.3f;
    }
  }
  EXPECT_NEAR(static_cast<double>(detected) / trials, 1 - o.miss_probability, 0.01);
  EXPECT_NEAR(static_cast<double>(fps) / trials, o.false_positive_rate, 0.05);
  EXPECT_NEAR(static_cast<double>(missed_joints) / joints, o.joint_miss_probability, 0.006);
  // Hardly visible: never cropped.
  for (int k = 0; k < 15; ++k) truth.vis[k] = JointVisibility::kOccluded;
  o.false_positive_rate = 0;
  for (int t = 0; t < 200; ++t) EXPECT_TRUE(perceive_persons(cam, {truth}, o, rng).crops.empty());
}

TEST(PerceptionModel, SegmentationErrsOnlyNearClassBoundaries) {
  PerceptionOptions o;
  LabelImage labels(200, 100, 1, semantic::kFloor);
  for (int v = 0; v < 100; ++v)
    for (int u = 100; u < 200; ++u) labels.at(u, v) = semantic::kWall;
  std::mt19937_64 rng(2);
  const sensor::ClassLogits L = segmentation_logits(labels, semantic::kNumClasses, o, rng);
  ASSERT_TRUE(L.consistent());
  long interior = 0, interior_wrong = 0, edge = 0, edge_wrong = 0;
  for (int y = 0; y < L.height; ++y)
    for (int x = 0; x < L.width; ++x) {
      int best = 0;
      for (int c = 1; c < L.num_classes; ++c)
        if (L.plane(c)[y * L.width + x] > L.plane(best)[y * L.width + x]) best = c;
      const int truth = labels.at(x, y);
      const int dist = std::min(std::abs(x - 100), std::abs(x - 99));
      if (dist > o.boundary_px + 1)
        ++interior, interior_wrong += best != truth;
      else if (dist < o.boundary_px)
        ++edge, edge_wrong += best != truth;
    }
  EXPECT_LT(static_cast<double>(interior_wrong) / interior, 1e-3);
  EXPECT_NEAR(static_cast<double>(edge_wrong) / edge, o.boundary_error_probability, 0.05);
}

}  // namespace
}  // namespace edgescene::sim
