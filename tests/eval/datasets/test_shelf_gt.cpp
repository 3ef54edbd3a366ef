#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <sstream>

#include "eval/datasets/shelf_gt.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

std::string body_tokens(int id, int J, double base, double conf = 1) {
  std::ostringstream s;
  s << id;
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < J; ++j) s << ' ' << base + 10 * r + j;
  for (int j = 0; j < J; ++j) s << ' ' << conf;
  return s.str();
}

TEST(SkeletonText, ParsesRowMajorLayoutIgnoringWhitespace) {
  std::istringstream in("2\t2\n1 " + body_tokens(3, 2, 0.5) + "\n\n2 " + body_tokens(0, 2, 1) + "\n" +
                        body_tokens(1, 2, 2, 0));
  const SkeletonSequence s = parse_skeleton_text(in, "mem");
  ASSERT_EQ(s.joint_count, 2);
  ASSERT_EQ(s.frames.size(), 2u);
  ASSERT_EQ(s.frames[0].bodies.size(), 1u);
  const SkeletonBody& b = s.frames[0].bodies[0];
  EXPECT_EQ(b.id, 3);
  // Rows x, y, z: x = base + j, y = base + 10 + j, z = base + 20 + j.
  EXPECT_DOUBLE_EQ(b.joints(0, 1), 1.5);
  EXPECT_DOUBLE_EQ(b.joints(1, 0), 10.5);
  EXPECT_DOUBLE_EQ(b.joints(2, 1), 21.5);
  EXPECT_TRUE(b.active(0));
  ASSERT_NE(s.frames[1].find(1), nullptr);
  EXPECT_FALSE(s.frames[1].find(1)->active(1));
  EXPECT_EQ(s.frames[1].find(2), nullptr);
}

TEST(SkeletonText, ReportsTruncationGarbageAndTrailingTokens) {
  auto error_of = [](const std::string& text) {
    std::istringstream in(text);
    try {
      parse_skeleton_text(in, "gt.txt");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string ok = "2 2\n1 " + body_tokens(0, 2, 0) + "\n0\n";
  EXPECT_EQ(error_of(ok), "no error");
  EXPECT_NE(error_of(ok.substr(0, ok.size() - 2)).find("frame 1: truncated: expected person count"), std::string::npos);
  EXPECT_NE(error_of(ok.substr(0, ok.size() - 5)).find("frame 0: truncated: expected joint confidence"),
            std::string::npos);
  EXPECT_NE(error_of("2 2\n1 0 0 1 2 x 4 5 1 1 0").find("frame 0: bad joint coordinate 'x'"), std::string::npos);
  EXPECT_NE(error_of(ok + " 7").find("trailing"), std::string::npos);
  EXPECT_NE(error_of("2 1\n-1").find("person count"), std::string::npos);
  EXPECT_NE(error_of("2 1\n1 0.5").find("person id"), std::string::npos);
  EXPECT_EQ(error_of("2 1\n1 0 0 1 2 x").rfind("skeleton file gt.txt, frame 0: ", 0), 0u);
}

// An upright SKEL19 skeleton, right side at −x, so it faces −y (right = forward × up), metres.
SkeletonBody skel19_person() {
  SkeletonBody b;
  b.id = 4;
  b.joints.resize(3, kSkel19Joints);
  b.conf = Eigen::VectorXd::Ones(kSkel19Joints);
  auto set = [&](int j, double x, double y, double z) { b.joints.col(j) = Eigen::Vector3d(x, y, z); };
  set(0, 0, 0, 1.0);        // pelvis
  set(1, 0, 0, 1.5);        // neck
  set(2, -0.1, 0, 1.0);     // R-hip
  set(3, 0.1, 0, 1.0);      // L-hip
  set(4, 0, -0.1, 1.65);    // nose
  set(5, -0.2, 0, 1.45);    // R-shoulder
  set(6, 0.2, 0, 1.45);     // L-shoulder
  set(7, -0.1, 0, 0.55);    // R-knee
  set(8, 0.1, 0, 0.55);     // L-knee
  set(9, -0.08, 0, 1.65);   // R-ear
  set(10, 0.08, 0, 1.65);   // L-ear
  set(11, -0.25, 0, 1.15);  // R-elbow
  set(12, 0.25, 0, 1.15);   // L-elbow
  set(13, -0.1, 0, 0.1);    // R-ankle
  set(14, 0.1, 0, 0.1);     // L-ankle
  set(15, -0.25, 0, 0.9);   // R-wrist
  set(16, 0.25, 0, 0.9);    // L-wrist
  set(17, 0.1, 0.15, 0);    // L-big-toe
  set(18, -0.1, 0.15, 0);   // R-big-toe
  return b;
}

TEST(Skel19ToShelf, MapsJointsAndApplies4DAHeadRule) {
  const SkeletonBody b = skel19_person();
  const Shelf15 s = skel19_to_shelf15(b);
  for (bool v : s.valid) EXPECT_TRUE(v);
  EXPECT_TRUE(s.joints.col(0).isApprox(b.joints.col(13)));   // R-ankle
  EXPECT_TRUE(s.joints.col(8).isApprox(b.joints.col(5)));    // R-shoulder
  EXPECT_TRUE(s.joints.col(11).isApprox(b.joints.col(16)));  // L-wrist
  EXPECT_TRUE(s.joints.col(14).isApprox(b.joints.col(0)));   // pelvis
  // bottom-head = (shoulder centre (0,0,1.45) + ear centre (0,0,1.65)) / 2.
  EXPECT_TRUE(s.joints.col(12).isApprox(Eigen::Vector3d(0, 0, 1.55)));
  // Face normal = (neck − pelvis) × (R − L) = (0,0,0.5) × (−0.4,0,0) ∝ −y: the facing direction.
  EXPECT_TRUE(s.joints.col(13).isApprox(Eigen::Vector3d(0, -0.125, 1.55 + 0.145)));
}

TEST(Skel19ToShelf, InactiveJointsStayInvalid) {
  SkeletonBody b = skel19_person();
  b.conf[7] = 0;  // R-knee
  b.conf[9] = 0;  // R-ear: ear centre falls back to the L-ear alone
  const Shelf15 s = skel19_to_shelf15(b);
  EXPECT_FALSE(s.valid[1]);
  EXPECT_TRUE(s.valid[12]);
  EXPECT_TRUE(s.joints.col(12).isApprox(Eigen::Vector3d(0.04, 0, 1.55)));
}

TEST(ShelfGtData, ShelfDevCountsMatchReadme) {
  ES_REQUIRE_DATA(gt_file, "shelf-dev/gt.txt");
  const SkeletonSequence gt = read_skeleton_text(gt_file);
  EXPECT_EQ(gt.joint_count, 15);
  ASSERT_EQ(gt.frames.size(), 150u);
  int actor1 = 0, actor3 = 0, other = 0, two = 0;
  double max_pelvis_err = 0;
  for (const auto& f : gt.frames) {
    two += f.bodies.size() == 2;
    for (const auto& b : f.bodies) {
      actor1 += b.id == 0;
      actor3 += b.id == 2;
      other += b.id == 1 || b.id == 3;
      EXPECT_DOUBLE_EQ(b.conf.minCoeff(), 1.0);
      max_pelvis_err = std::max(max_pelvis_err, (b.joints.col(14) - (b.joints.col(2) + b.joints.col(3)) / 2).norm());
      // Metres, z up: ankles near the floor, head above 1 m.
      EXPECT_LT(b.joints(2, 0), 0.4);
      EXPECT_GT(b.joints(2, 13), 1.0);
    }
  }
  EXPECT_EQ(actor1, 150);
  EXPECT_EQ(actor3, 78);
  EXPECT_EQ(other, 0);
  EXPECT_EQ(two, 78);
  EXPECT_LT(max_pelvis_err, 1e-5);

  ES_REQUIRE_DATA(skel_file, "shelf-dev/skel_4da.txt");
  const SkeletonSequence skel = read_skeleton_text(skel_file);
  EXPECT_EQ(skel.joint_count, kSkel19Joints);
  ASSERT_EQ(skel.frames.size(), 150u);
  for (const auto& f : skel.frames) {
    EXPECT_GE(f.bodies.size(), 2u);
    EXPECT_LE(f.bodies.size(), 3u);
    for (const auto& b : f.bodies) {
      EXPECT_GE(b.id, 0);
      EXPECT_LE(b.id, 2);
    }
  }
}

}  // namespace
}  // namespace edgescene::eval
