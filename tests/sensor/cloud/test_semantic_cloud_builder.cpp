#include "sensor/cloud/semantic_cloud_builder.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "core/log_prob.hpp"
#include "sim/room_depth.hpp"

namespace edgescene::sensor {
namespace {

struct RoomFrame {
  sim::DepthFrame frame;
  DepthImage depth;
  Eigen::Matrix3d K;
};

RoomFrame room_frame() {
  RoomFrame r;
  r.frame = sim::render_depth(sim::furnished_room(), sim::d455_bench_pose());
  r.depth = DepthImage(r.frame.width, r.frame.height, 1);
  r.depth.data = r.frame.depth;
  const auto& c = r.frame.camera;
  r.K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return r;
}

TEST(SemanticCloudBuilder, RoomFloorIsLabelledFloorFromExtrinsics) {
  const RoomFrame r = room_frame();
  SemanticCloudInput in;
  in.depth = &r.depth;
  in.K = r.K;
  in.T_world_camera = r.frame.T_world_camera;
  in.floor_z = sim::furnished_room().room_min.z();
  SemanticCloudStats st;
  const SemanticCloud c = build_semantic_cloud(in, {}, &st);
  ASSERT_TRUE(c.consistent());
  EXPECT_EQ(st.pixels, std::size_t(848) * 480);
  EXPECT_GT(st.voxels, 1000u);
  EXPECT_LE(st.inliers, st.voxels);
  EXPECT_GT(st.floor, 100u);
  // Every point whose world height is < 5 cm is floor; none above 30 cm is.
  int low = 0, low_floor = 0, high_floor = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double z = (r.frame.T_world_camera * c.points[i].cast<double>()).z() - in.floor_z;
    const bool floor = argmax(c.class_probs(i)) == semantic::kFloor;
    if (z < 0.05) ++low, low_floor += floor;
    if (z > 0.30) high_floor += floor;
  }
  EXPECT_GT(low, 100);
  EXPECT_EQ(low_floor, low);
  EXPECT_EQ(high_floor, 0);
}

TEST(SemanticCloudBuilder, RansacAgreesWithExtrinsicsOnTheRoom) {
  const RoomFrame r = room_frame();
  SemanticCloudInput in;
  in.depth = &r.depth;
  in.K = r.K;
  SemanticCloudStats st;
  const SemanticCloud c = build_semantic_cloud(in, {}, &st);
  EXPECT_TRUE(st.ransac);
  ASSERT_TRUE(st.ground_found);
  in.T_world_camera = r.frame.T_world_camera;
  SemanticCloudStats st2;
  build_semantic_cloud(in, {}, &st2);
  EXPECT_NEAR(static_cast<double>(st.floor), static_cast<double>(st2.floor), 0.1 * st2.floor);
}

TEST(SemanticCloudBuilder, AllNanDepthGivesAnEmptyCloudAndCountsEveryPixel) {
  DepthImage d(64, 48, 1, std::numeric_limits<float>::quiet_NaN());
  SemanticCloudInput in;
  in.depth = &d;
  in.K << 50, 0, 32, 0, 50, 24, 0, 0, 1;
  SemanticCloudStats st;
  const SemanticCloud c = build_semantic_cloud(in, {}, &st);
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(st.invalid_depth, 64u * 48);
  DepthImage empty;
  in.depth = &empty;
  EXPECT_THROW(build_semantic_cloud(in), std::invalid_argument);
}

TEST(SemanticCloudBuilder, MalformedLogitsAreAnError) {
  DepthImage d(64, 48, 1, 2.f);
  ClassLogits L;
  L.width = 8;
  L.height = 6;
  L.num_classes = 16;
  L.image_width = 64;
  L.image_height = 48;
  L.data.assign(10, 0.f);
  SemanticCloudInput in;
  in.depth = &d;
  in.K << 50, 0, 32, 0, 50, 24, 0, 0, 1;
  in.logits = &L;
  EXPECT_THROW(build_semantic_cloud(in), std::invalid_argument);
}

TEST(SemanticCloudBuilder, ThreadsGiveTheSingleThreadedCloudBitForBit) {
  // The room frame with logits from the rendered labels and a box on the person: every thread count
  // gives the same points, probabilities and stage counts.
  const RoomFrame r = room_frame();
  ClassLogits L;
  L.width = L.image_width = r.frame.width;
  L.height = L.image_height = r.frame.height;
  L.num_classes = semantic::kNumClasses;
  L.data.assign(std::size_t(L.num_classes) * L.width * L.height, 0.f);
  for (std::size_t i = 0; i < r.frame.label.size(); ++i)
    if (r.frame.label[i] >= 0) L.plane(r.frame.label[i])[i] = 4.f;
  // Three boxes, so that the fusion's boxes spread over the threads too.
  Detections boxes(3);
  boxes[0].box = Eigen::Vector4d(300, 100, 500, 400);
  boxes[0].score = 0.8;
  boxes[0].cls = semantic::kChair;
  boxes[1].box = Eigen::Vector4d(50, 150, 250, 450);
  boxes[1].score = 0.7;
  boxes[1].cls = semantic::kTable;
  boxes[2].box = Eigen::Vector4d(350, 150, 450, 300);
  boxes[2].score = 0.9;
  boxes[2].cls = semantic::kComputer;
  SemanticCloudInput in;
  in.depth = &r.depth;
  in.K = r.K;
  in.logits = &L;
  in.detections = &boxes;
  in.T_world_camera = r.frame.T_world_camera;
  SemanticCloudStats s1;
  const SemanticCloud one = build_semantic_cloud(in, {}, &s1);
  EXPECT_EQ(s1.threads, 1);
  EXPECT_GT(s1.fused, 0u);
  for (int t : {2, 4, 0}) {
    SemanticCloudOptions o;
    o.threads = t;
    SemanticCloudStats st;
    const SemanticCloud many = build_semantic_cloud(in, o, &st);
    if (t > 0) {
      EXPECT_EQ(st.threads, t);
    }
    ASSERT_EQ(many.points.size(), one.points.size());
    EXPECT_TRUE(many.points == one.points) << "threads " << t;
    EXPECT_TRUE(many.probs == one.probs) << "threads " << t;
    EXPECT_EQ(st.inliers, s1.inliers);
    EXPECT_EQ(st.fused, s1.fused);
    EXPECT_EQ(st.cleared, s1.cleared);
  }
}

}  // namespace
}  // namespace edgescene::sensor
