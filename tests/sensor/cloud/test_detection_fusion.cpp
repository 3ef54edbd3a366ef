#include "sensor/cloud/detection_fusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "core/semantic_classes.hpp"
#include "sensor/cloud/logit_projection.hpp"

namespace edgescene::sensor::cloud {
namespace {

TEST(DetectionFusion, OnlyTheObjectsOwnPointsTakeTheBoxClass) {
  // A chair (z = 2 m) in front of a wall (z = 3.5 m); both project inside the box.
  std::vector<Eigen::Vector3f> pts;
  std::vector<Eigen::Vector2f> px;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      pts.emplace_back(-0.2f + 0.04f * i, -0.2f + 0.04f * j, 2.f);
      pts.emplace_back(-0.4f + 0.08f * i, -0.4f + 0.08f * j, 3.5f);
    }
  Eigen::Matrix3d K;
  K << 400, 0, 200, 0, 400, 200, 0, 0, 1;
  px = project_to_image(pts, K);
  const int C = 16;
  std::vector<float> probs(pts.size() * C, 1.f / C);
  std::vector<int> am(pts.size(), semantic::kWall);
  std::vector<char> fixed(pts.size(), 0);
  Detection chair;
  chair.box = Eigen::Vector4d(100, 100, 300, 300);
  chair.score = 0.9;
  chair.cls = semantic::kChair;
  DetectionFusionInput in{pts, px, am, fixed, 1.0 / 400, semantic::kPerson};
  const auto st = fuse_detections(in, {chair}, C, probs);
  EXPECT_GT(st.fused, 50u);
  int chair_near = 0, chair_far = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float* row = probs.data() + i * C;
    const bool is_chair = std::max_element(row, row + C) - row == semantic::kChair;
    (pts[i].z() < 3 ? chair_near : chair_far) += is_chair;
  }
  EXPECT_GT(chair_near, 50);  // the box centre's Gaussian weight decides near the box edges
  EXPECT_EQ(chair_far, 0);
}

TEST(DetectionFusion, ThreadsGiveTheSingleThreadedRowsWithManyBoxes) {
  // Six objects of different sizes in front of a wall, seven boxes (one inside another, one person):
  // the point bands and the boxes spread over threads give the one-thread rows and counts exactly.
  std::vector<Eigen::Vector3f> pts;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.01f, 0.01f);
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 120; ++j) pts.emplace_back(-2.f + 0.02f * i, -1.2f + 0.02f * j, 4.f + jitter(rng));
  for (int o = 0; o < 6; ++o)
    for (int i = 0; i < 10 + 6 * o; ++i)
      for (int j = 0; j < 20; ++j)
        pts.emplace_back(-1.8f + 0.6f * o + 0.015f * i, -0.5f + 0.015f * j, 2.5f + jitter(rng));
  Eigen::Matrix3d K;
  K << 400, 0, 400, 0, 400, 240, 0, 0, 1;
  const std::vector<Eigen::Vector2f> px = project_to_image(pts, K);
  const int C = 16;
  std::vector<int> am(pts.size(), semantic::kWall);
  for (std::size_t i = 24'000; i < pts.size(); i += 3) am[i] = semantic::kChair;
  std::vector<char> fixed(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); i += 17) fixed[i] = 1;
  Detections boxes;
  const int cls[6] = {semantic::kChair, semantic::kTable,    semantic::kPerson,
                      semantic::kChair, semantic::kComputer, semantic::kTable};
  for (int o = 0; o < 6; ++o) {
    Detection d;
    const double u0 = 400 + 400 * (-1.8 + 0.6 * o) / 2.5;
    d.box = Eigen::Vector4d(u0 - 8, 240 - 90, u0 + 400 * (0.015 * (10 + 6 * o)) / 2.5 + 8, 240 + 50);
    d.score = 0.6 + 0.05 * o;
    d.cls = cls[o];
    boxes.push_back(d);
  }
  Detection inner = boxes[5];
  inner.box = Eigen::Vector4d(boxes[5].box[0] + 10, boxes[5].box[1] + 20, boxes[5].box[2] - 10, boxes[5].box[3] - 20);
  inner.cls = semantic::kComputer;
  boxes.push_back(inner);
  const DetectionFusionInput in{pts, px, am, fixed, 1.0 / 400, semantic::kPerson};
  std::vector<float> one(pts.size() * C, 1.f / C);
  for (std::size_t i = 0; i < pts.size(); ++i) one[i * C + static_cast<std::size_t>(am[i])] = 0.5f;
  std::vector<float> start = one;
  const DetectionFusionStats s1 = fuse_detections(in, boxes, C, one);
  EXPECT_GT(s1.fused, 1000u);
  EXPECT_GT(s1.cleared, 0u);
  for (int t : {2, 3, 0}) {
    DetectionFusionOptions o;
    o.threads = t;
    std::vector<float> many = start;
    const DetectionFusionStats st = fuse_detections(in, boxes, C, many, o);
    EXPECT_EQ(st.fused, s1.fused) << "threads " << t;
    EXPECT_EQ(st.cleared, s1.cleared) << "threads " << t;
    EXPECT_TRUE(many == one) << "threads " << t;
  }
}

}  // namespace
}  // namespace edgescene::sensor::cloud
