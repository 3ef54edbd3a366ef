#include <gtest/gtest.h>

#include <Eigen/LU>

#include "core/calibration_import.hpp"
#include "eval/datasets/panoptic_skeleton.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

std::string body(int id, const std::vector<double>& j76) {
  std::string s = R"({"id": )" + std::to_string(id) + R"(, "joints19": [)";
  for (std::size_t i = 0; i < j76.size(); ++i) s += (i ? ", " : "") + std::to_string(j76[i]);
  return s + "]}";
}

TEST(PanopticSkeleton, ConvertsCentimetresYDownToMetresZUp) {
  std::vector<double> j(76, 0.0);
  for (int k = 0; k < 19; ++k) {
    j[4 * k] = 10.0 * k;    // x (cm)
    j[4 * k + 1] = -100.0;  // y (cm, down): 1 m above the floor
    j[4 * k + 2] = 50.0;    // z (cm)
    j[4 * k + 3] = 0.5;
  }
  j[4 * 16 + 3] = -1;  // lEar missing
  const std::string text =
      R"({"version": 0.7, "univTime": 1500.5, "fpsType": "hd_29_97", "bodies": [)" + body(7, j) + "]}";
  const PanopticFrame f = parse_panoptic_skeleton(text, "mem");
  EXPECT_EQ(f.fps_type, "hd_29_97");
  EXPECT_EQ(f.persons.stamp, from_seconds(1.5005));
  ASSERT_EQ(f.persons.persons.size(), 1u);
  const Person3D& p = f.persons.persons[0];
  EXPECT_EQ(p.id, 7);
  EXPECT_EQ(p.num_valid(), 18);
  EXPECT_FALSE(p.joints[kLEar].valid());
  // coco19 2 = BodyCenter → kMidHip at x = 20 cm; y_down −100 cm → z_up +1 m; z 50 cm → y 0.5 m.
  EXPECT_TRUE(p.joints[kMidHip].pos.isApprox(Eigen::Vector3d(0.2, 0.5, 1.0)));
  EXPECT_TRUE(p.joints[kRAnkle].pos.isApprox(Eigen::Vector3d(1.4, 0.5, 1.0)));  // coco19 14
  EXPECT_DOUBLE_EQ(p.joints[kNeck].conf, 0.5);
  EXPECT_DOUBLE_EQ(p.score, 0.5);
}

TEST(PanopticSkeleton, Coco19MapIsABijectionOntoOurJoints) {
  std::array<int, kNumJoints> hits{};
  for (int j : coco19_to_joint()) ++hits[j];
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_EQ(coco19_to_joint()[2], kMidHip);
  EXPECT_EQ(coco19_to_joint()[9], kRShoulder);
  EXPECT_EQ(coco19_to_joint()[17], kREye);
}

TEST(PanopticSkeleton, AxisChangeIsAProperRotation) {
  const Eigen::Matrix3d A = panoptic_axes_to_z_up();
  EXPECT_NEAR(A.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((A * A.transpose()).isIdentity(1e-12));
}

TEST(PanopticSkeleton, RejectsMalformedBodies) {
  EXPECT_THROW(parse_panoptic_skeleton("{\"bodies\": [{\"id\": 0, \"joints19\": [1, 2]}]}", "m"), std::runtime_error);
  EXPECT_THROW(parse_panoptic_skeleton("{\"bodies\": 3}", "m"), std::runtime_error);
  EXPECT_THROW(parse_panoptic_skeleton("[", "m"), std::runtime_error);
  // A time whose nanoseconds no int64 holds (its cast would be undefined).
  EXPECT_THROW(parse_panoptic_skeleton("{\"univTime\": 1e300, \"bodies\": []}", "m"), std::runtime_error);
  EXPECT_EQ(parse_panoptic_skeleton("{\"univTime\": 1500.5, \"bodies\": []}", "m").persons.stamp, 1'500'500'000);
}

TEST(PanopticSkeletonData, FixturesArePlausibleSeatedPeople) {
  ES_REQUIRE_DATA(dir, "panoptic");
  const auto band1 = dir / "160906_band1" / "hdPose3d_stage1_coco19";
  for (const char* name : {"body3DScene_00000168.json", "body3DScene_00000169.json"}) {
    const PanopticFrame f = read_panoptic_skeleton(band1 / name);
    ASSERT_EQ(f.persons.persons.size(), 3u);
    // README: in each band1 frame body 0 misses 1 joint and body 2 misses 3.
    EXPECT_EQ(f.persons.persons[0].num_valid(), 18);
    EXPECT_EQ(f.persons.persons[1].num_valid(), 19);
    EXPECT_EQ(f.persons.persons[2].num_valid(), 16);
    for (const Person3D& p : f.persons.persons) {
      // Ankles 6–18 cm above the floor, necks 0.92–1.06 m (seated), in metres with z up.
      for (int j : {kLAnkle, kRAnkle})
        if (p.joints[j].valid()) {
          EXPECT_GT(p.joints[j].pos.z(), 0.03);
          EXPECT_LT(p.joints[j].pos.z(), 0.21);
        }
      ASSERT_TRUE(p.joints[kNeck].valid());
      EXPECT_GT(p.joints[kNeck].pos.z(), 0.90);
      EXPECT_LT(p.joints[kNeck].pos.z(), 1.08);
      EXPECT_GT(p.joints[kNose].pos.z(), p.joints[kMidHip].pos.z());
    }
  }
  // Converted skeletons and converted cameras give the README's raw-frame count: 1452 of 1643
  // projections inside the 1920 × 1080 images, so both use the same axis change.
  const Rig rig = import_panoptic(dir / "160906_band1" / "calibration_160906_band1.json");
  ASSERT_EQ(rig.size(), 31u);
  const PanopticFrame f = read_panoptic_skeleton(band1 / "body3DScene_00000168.json");
  int inside = 0, total = 0;
  for (const Camera& cam : rig.cameras)
    for (const Person3D& p : f.persons.persons)
      for (const Joint3D& j : p.joints) {
        if (!j.valid()) continue;
        ++total;
        const auto px = cam.project(j.pos);
        inside += px && cam.in_image(*px);
      }
  EXPECT_EQ(total, 31 * 53);
  EXPECT_EQ(inside, 1452);
}

}  // namespace
}  // namespace edgescene::eval
