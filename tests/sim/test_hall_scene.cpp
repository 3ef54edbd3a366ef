#include <gtest/gtest.h>

#include <algorithm>

#include "core/rig_io.hpp"
#include "core/semantic_classes.hpp"
#include "sim/hall_rig.hpp"
#include "sim/hall_scene.hpp"

namespace edgescene::sim {
namespace {

TEST(HallScene, DefaultIsThePapersHallWithFurnitureAndAMovedChair) {
  const HallScene s = default_hall();
  EXPECT_DOUBLE_EQ(s.size.x(), 12);
  EXPECT_DOUBLE_EQ(s.size.y(), 22);
  EXPECT_EQ(s.seats.size(), 24u);  // six tables with four chairs
  ASSERT_EQ(s.moves.size(), 1u);
  for (int cls : {semantic::kTable, semantic::kChair, semantic::kComputer, semantic::kDoor, semantic::kWindow})
    EXPECT_TRUE(std::any_of(s.objects.begin(), s.objects.end(), [&](const SceneObject& o) { return o.box.cls == cls; }))
        << semantic::class_name(cls);
  // The moved chair is where the file says before the move and displaced after it.
  const auto before = s.object_boxes(s.moves[0].object, s.moves[0].at_s - 0.01);
  const auto after = s.object_boxes(s.moves[0].object, s.moves[0].at_s + 0.01);
  ASSERT_EQ(before.size(), 2u);  // seat and backrest
  EXPECT_TRUE((after[0].min - before[0].min).isApprox(s.moves[0].offset));
  EXPECT_EQ(s.moves_done(0), 0);
  EXPECT_EQ(s.moves_done(s.moves[0].at_s), 1);
}

TEST(HallScene, BadFilesFailWithTheProblem) {
  const std::string base = "hall: {size: [10, 10, 3]}\nlanes: {x: [5], y: [5]}\n";
  EXPECT_NO_THROW(parse_hall_scene(base, "t"));
  auto fails_with = [&](const std::string& text, const std::string& what) {
    try {
      parse_hall_scene(text, "t.yaml");
      ADD_FAILURE() << "no error for: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("t.yaml", 0), 0u) << e.what();
    }
  };
  fails_with("hall: [", "YAML");
  fails_with("lanes: {x: [5], y: [5]}\n", "hall.size");
  fails_with(base + "objects:\n  - {name: a, class: sofa_bed, min: [1, 1, 0], max: [2, 2, 1]}\n", "class");
  fails_with(base + "objects:\n  - {name: a, class: table, min: [1, 1], max: [2, 2, 1]}\n", "min");
  fails_with(base + "moves:\n  - {object: ghost, at_s: 1, by: [1, 0, 0]}\n", "ghost");
  fails_with("hall: {size: [10, 10, 3]}\nlanes: {x: [50], y: [5]}\n", "outside");
  fails_with(base + "chairs:\n  - {name: c, at: [2, 2], facing: up}\n", "facing");
}

TEST(HallScene, SurfaceClassAndPriorPoints) {
  const HallScene s = default_hall();
  EXPECT_EQ(surface_class_near(s, {6, 11, 0.02}, 0, 0.1), semantic::kFloor);
  EXPECT_EQ(surface_class_near(s, {0.03, 15, 2.5}, 0, 0.1), semantic::kWall);
  EXPECT_EQ(surface_class_near(s, {3.2, 4.5, 0.76}, 0, 0.1), semantic::kTable);  // table t1's top, beside its screen
  EXPECT_EQ(surface_class_near(s, {6, 11, 2.0}, 0, 0.1), -1);                    // mid-air
  std::vector<Eigen::Vector3f> pts;
  std::vector<int> labels;
  prior_points(s, pts, labels);
  ASSERT_EQ(pts.size(), labels.size());
  // Floor, ceiling and walls at 5 cm: 2·(12·22 + 12·4 + 22·4) m² / 0.0025 m².
  EXPECT_EQ(pts.size(), 2u * (240 * 440 + 240 * 80 + 440 * 80));
  for (int cls : {semantic::kFloor, semantic::kCeiling, semantic::kWall, semantic::kDoor, semantic::kWindow})
    EXPECT_GT(std::count(labels.begin(), labels.end(), cls), 100) << semantic::class_name(cls);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), semantic::kTable), 0);  // furniture is not the building
}

TEST(HallRig, TwentyCeilingCamerasFourRgbdWithThermalRoundTrip) {
  const HallScene s = default_hall();
  RigExtras extras;
  const Rig rig = make_hall_rig(s, {}, &extras);
  ASSERT_EQ(rig.size(), 20u);
  int rgbd = 0;
  for (const Camera& c : rig.cameras) {
    rgbd += c.kind == CameraKind::kRgbd;
    EXPECT_NEAR(c.center().z(), 3.6, 1e-9);
    EXPECT_LT(c.T_world_camera().linear().col(2).z(), -0.3) << c.id << " looks down";
    // The hall's centre at torso height is in view.
    const auto px = c.project({6, 11, 1.0});
    ASSERT_TRUE(px) << c.id;
    EXPECT_TRUE(c.in_image(*px)) << c.id;
  }
  EXPECT_EQ(rgbd, 4);
  ASSERT_EQ(extras.size(), 4u);
  for (const auto& [id, ex] : extras) {
    ASSERT_TRUE(ex.thermal);
    EXPECT_EQ(ex.thermal->image_size, Eigen::Vector2i(160, 120));
  }
  RigExtras back;
  const Rig again = parse_rig_yaml(rig_to_yaml(rig, extras), "roundtrip", &back);
  ASSERT_EQ(again.size(), rig.size());
  EXPECT_TRUE(again.cameras[7].T_world_camera().isApprox(rig.cameras[7].T_world_camera(), 1e-12));
  EXPECT_EQ(back.size(), 4u);
}

}  // namespace
}  // namespace edgescene::sim
