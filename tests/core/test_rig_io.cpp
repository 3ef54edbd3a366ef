// YAML rig files: exact round trips, the accepted spellings, and a clear error for every broken input.
#include <gtest/gtest.h>

#include <random>

#include "core/rig_io.hpp"
#include "core/rig_test_util.hpp"
#include "test_data.hpp"

namespace edgescene {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) { return test::rig_temp_path(name); }
fs::path temp_file(const std::string& name, const std::string& content) { return test::rig_temp_file(name, content); }

Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 3.0;
  return T;
}

Rig random_rig(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1, 1);
  Rig rig;
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d K;
    K << 900 + 100 * u(rng), 0.3 * u(rng), 640 + 20 * u(rng), 0, 905 + 100 * u(rng), 360 + 20 * u(rng), 0, 0, 1;
    const Distortion d{0.2 * u(rng), 0.05 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng), i % 2 ? 0.0 : 0.01 * u(rng)};
    rig.cameras.emplace_back(i == 1 ? "0" : "cam " + std::to_string(i), i % 2 ? CameraKind::kRgb : CameraKind::kRgbd,
                             Eigen::Vector2i(1280 + i, 720 - i), K, d, random_pose(rng));
  }
  return rig;
}

void expect_same(const Rig& a, const Rig& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Camera &x = a.cameras[i], &y = b.cameras[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.image_size, y.image_size);
    EXPECT_LE((x.K() - y.K()).cwiseAbs().maxCoeff(), tol * 1e3);  // K entries are ~1e3: relative 1e-12
    EXPECT_LE((x.T_world_camera().matrix() - y.T_world_camera().matrix()).cwiseAbs().maxCoeff(), tol);
    EXPECT_LE(std::abs(x.distortion.k1 - y.distortion.k1), tol);
    EXPECT_LE(std::abs(x.distortion.k2 - y.distortion.k2), tol);
    EXPECT_LE(std::abs(x.distortion.p1 - y.distortion.p1), tol);
    EXPECT_LE(std::abs(x.distortion.p2 - y.distortion.p2), tol);
    EXPECT_LE(std::abs(x.distortion.k3 - y.distortion.k3), tol);
  }
}

TEST(RigYaml, SaveLoadRoundTripIsExact) {
  std::mt19937 rng(7);
  const Rig rig = random_rig(rng, 5);
  RigExtras extras;
  SensorBlock depth;
  depth.image_size = {848, 480};
  depth.K << 420.5, 0, 421.25, 0, 420.75, 239.5, 0, 0, 1;
  depth.T_camera_sensor = random_pose(rng);
  SensorBlock thermal;
  thermal.image_size = {160, 120};
  thermal.K << 140, 0, 80, 0, 140, 60, 0, 0, 1;
  thermal.distortion.k1 = -0.3;
  thermal.T_camera_sensor.translation() =
      Eigen::Vector3d(-0.01155, 0.02348, 0);  // docs/reference/original-system.md's JT offset
  extras["cam 0"].depth = depth;
  extras["cam 0"].thermal = thermal;
  extras["0"].depth = depth;

  const fs::path p = temp_path("roundtrip.yaml");
  save_rig_yaml(rig, p, extras);
  RigExtras back_extras;
  const Rig back = load_rig_yaml(p, &back_extras);
  expect_same(rig, back, 1e-12);
  ASSERT_EQ(back_extras.size(), 2u);
  ASSERT_TRUE(back_extras["cam 0"].depth && back_extras["cam 0"].thermal);
  EXPECT_FALSE(back_extras["0"].thermal.has_value());
  const SensorBlock& t = *back_extras["cam 0"].thermal;
  EXPECT_EQ(t.image_size, thermal.image_size);
  EXPECT_EQ(t.K, thermal.K);
  EXPECT_EQ(t.distortion.k1, -0.3);
  EXPECT_LE((t.T_camera_sensor.matrix() - thermal.T_camera_sensor.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((back_extras["0"].depth->T_camera_sensor.matrix() - depth.T_camera_sensor.matrix()).cwiseAbs().maxCoeff(),
            1e-12);
  // Saving what was loaded writes the same text again.
  EXPECT_EQ(rig_to_yaml(back, back_extras), rig_to_yaml(rig, extras));
  // And the projections agree.
  const Eigen::Vector3d X(0.3, -0.2, 1.0);
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const auto a = rig.cameras[i].project(X), b = back.cameras[i].project(X);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      EXPECT_LT((*a - *b).norm(), 1e-9);
    }
  }
}

TEST(RigYaml, ImportedRigsRoundTrip) {
  ES_REQUIRE_DATA(calib, "pose2sim-demo/calibration/Calib_qualisys.toml");
  const Rig rig = import_pose2sim(calib);
  const fs::path p = temp_path("pose2sim.yaml");
  save_rig_yaml(rig, p);
  expect_same(rig, load_rig(p), 1e-12);
  expect_same(rig, load_rig(p, RigFormat::kYaml), 1e-12);
}

TEST(RigYaml, AcceptsFlatKFourDistortionsAndTinyRotationDrift) {
  // R about z by 30° written to 7 digits (drift ~1e-7), K flat, 4 distortion values, no extras.
  const fs::path p = temp_file("hand.yaml", R"(# a hand-written rig
cameras:
  - id: 3
    kind: rgbd
    image_size: [640, 480]
    K: [500, 0, 320, 0, 501, 240, 0, 0, 1]
    distortion: [-0.1, 0.01, 0.001, -0.002]
    T_world_camera:
      - [0.8660254, -0.5, 0, 1.5]
      - [0.5, 0.8660254, 0, -2]
      - [0, 0, 1, +2.5]
      - [0, 0, 0, 1]
  - id: "b"
    kind: rgb
    image_size: [1920.0, 1080]
    K: [[1000, 0, 960], [0, 1000, 540], [0, 0, 1]]
    T_world_camera: [[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 3], [0, 0, 0, 1]]
)");
  RigExtras extras;
  const Rig rig = load_rig(p);
  ASSERT_EQ(rig.size(), 2u);
  const Camera& a = rig.cameras[0];
  EXPECT_EQ(a.id, "3");
  EXPECT_EQ(a.kind, CameraKind::kRgbd);
  EXPECT_EQ(a.K()(1, 1), 501);
  EXPECT_EQ(a.distortion.p2, -0.002);
  EXPECT_EQ(a.distortion.k3, 0.0);
  const Eigen::Matrix3d R = a.T_world_camera().linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);  // re-orthonormalised
  EXPECT_LT((R - Eigen::Matrix3d(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()))).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(a.center(), Eigen::Vector3d(1.5, -2, 2.5));
  const Camera& b = rig.cameras[1];
  EXPECT_EQ(b.id, "b");
  EXPECT_TRUE(b.distortion.is_zero());
  EXPECT_EQ(b.image_size, Eigen::Vector2i(1920, 1080));
  // This camera looks along world +y from (0, 0, 3): a point 2 m ahead lands on the principal point.
  EXPECT_LT((*b.project(Eigen::Vector3d(0, 2, 3)) - Eigen::Vector2d(960, 540)).norm(), 1e-12);
}

// One valid camera; each failure test edits one line of it.
const std::string kValid = R"(cameras:
  - id: c0
    kind: rgb
    image_size: [640, 480]
    K: [[500, 0, 320], [0, 500, 240], [0, 0, 1]]
    distortion: [0, 0, 0, 0, 0]
    T_world_camera: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
)";

std::string edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  return s;
}

TEST(RigYaml, ClearErrors) {
  ASSERT_EQ(parse_rig_yaml(kValid, "valid").size(), 1u);
  EXPECT_ERROR(load_rig_yaml("/nonexistent/rig.yaml"), "/nonexistent/rig.yaml", "cannot open");
  EXPECT_ERROR(load_rig(temp_file("broken.yaml", "cameras: [ {id: a, kind: rgb\n")), "broken.yaml", "invalid YAML");
  EXPECT_ERROR(parse_rig_yaml("cams: []\n", "f.yaml"), "f.yaml", "missing key 'cameras'");
  EXPECT_ERROR(parse_rig_yaml("- 1\n- 2\n", "f.yaml"), "top level");
  EXPECT_ERROR(parse_rig_yaml("cameras: []\n", "f.yaml"), "no cameras");
  EXPECT_ERROR(parse_rig_yaml(edit("  - id: c0\n", "  - name: c0\n"), "f.yaml"), "cameras[0]", "missing key 'id'");
  EXPECT_ERROR(parse_rig_yaml(edit("    K: [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\n", ""), "f.yaml"),
               "f.yaml: camera 'c0'", "missing key 'K'");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 500, 240]", "[0, abc, 240]"), "f.yaml"), "camera 'c0'",
               "K[1][1] is not a number ('abc')", "line 5");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 500, 240]", "[0, .nan, 240]"), "f.yaml"), "K[1][1] is not a finite number");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 0, 1, 0], [0, 0, 0, 1]]", "[0, 0, 1, .inf], [0, 0, 0, 1]]"), "f.yaml"),
               "T_world_camera[2][3] is not a finite number");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 500, 240]", "[0, 0, 240]"), "f.yaml"), "K is not invertible");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 0, 1]]", "[0, 0, 2]]"), "f.yaml"), "K last row must be [0, 0, 1]");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 500, 240], ", ""), "f.yaml"), "K must have 3 rows");
  EXPECT_ERROR(parse_rig_yaml(edit("[[1, 0, 0, 0]", "[[1.001, 0, 0, 0]"), "f.yaml"), "camera 'c0'",
               "T_world_camera rotation is not orthonormal");
  EXPECT_ERROR(parse_rig_yaml(edit("[[1, 0, 0, 0]", "[[-1, 0, 0, 0]"), "f.yaml"), "reflection");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 0, 0, 1]]", "[0, 0, 0.5, 1]]"), "f.yaml"), "T_world_camera last row");
  EXPECT_ERROR(parse_rig_yaml(edit("[640, 480]", "[640, 0]"), "f.yaml"), "camera 'c0'", "image_size must be positive");
  EXPECT_ERROR(parse_rig_yaml(edit("[640, 480]", "[-640, 480]"), "f.yaml"), "image_size must be positive");
  EXPECT_ERROR(parse_rig_yaml(edit("[640, 480]", "[640]"), "f.yaml"), "image_size must be [W, H]");
  EXPECT_ERROR(parse_rig_yaml(edit("kind: rgb", "kind: lidar"), "f.yaml"), "kind must be 'rgbd' or 'rgb'");
  EXPECT_ERROR(parse_rig_yaml(edit("[0, 0, 0, 0, 0]", "[0, 0, 0]"), "f.yaml"), "distortion must hold 5 numbers");
  EXPECT_ERROR(parse_rig_yaml(kValid + kValid.substr(kValid.find("  - id")), "f.yaml"), "duplicate camera id 'c0'");
  EXPECT_ERROR(
      parse_rig_yaml(edit("    T_world", "    depth: {K: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n    T_world"), "f.yaml"),
      "camera 'c0': depth", "missing key 'image_size'");
  EXPECT_ERROR(parse_rig_yaml(edit("    T_world",
                                   "    thermal: {K: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], image_size: "
                                   "[160, 120], T_camera_depth: [[1, 0, 0, 0], [0, 1, 0, 0], "
                                   "[0, 0, 1, 0], [0, 0, 0, 1]]}\n    T_world"),
                              "f.yaml"),
               "thermal", "missing key 'T_camera_thermal'");
}

TEST(RigYaml, SaveRefusesAnInvalidRig) {
  Rig rig;
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  rig.cameras.emplace_back("a", CameraKind::kRgb, Eigen::Vector2i(640, 480), K, Distortion{},
                           Eigen::Isometry3d::Identity());
  rig.cameras.push_back(rig.cameras[0]);
  EXPECT_ERROR(save_rig_yaml(rig, temp_path("dup.yaml")), "duplicate camera id 'a'");
  rig.cameras[1].id = "b";
  rig.cameras[1].distortion.k2 = std::nan("");
  EXPECT_ERROR(validate_rig(rig, "mem"), "mem: camera 'b'", "distortion k2 is not a finite number");
  rig.cameras[1].distortion.k2 = 0;
  rig.cameras[1].image_size = {0, 480};
  EXPECT_ERROR(validate_rig(rig, "mem"), "image_size must be positive");
  rig.cameras[1].image_size = {640, 480};
  EXPECT_NO_THROW(validate_rig(rig, "mem"));
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.01;
  rig.cameras[1].set_T_world_camera(scaled);
  EXPECT_ERROR(validate_rig(rig, "mem"), "not orthonormal");
}

TEST(RigFormats, NamesAndDetection) {
  for (RigFormat f :
       {RigFormat::kYaml, RigFormat::k4da, RigFormat::kVoxelPose, RigFormat::kPose2Sim, RigFormat::kPanoptic})
    EXPECT_EQ(parse_rig_format(to_string(f)), f);
  EXPECT_ERROR(parse_rig_format("csv"), "unknown rig format 'csv'");

  EXPECT_EQ(detect_rig_format(temp_file("a.yml", kValid)), RigFormat::kYaml);
  EXPECT_EQ(detect_rig_format(temp_file("a.rig", kValid)), RigFormat::kYaml);
  EXPECT_EQ(detect_rig_format(temp_file("a.toml", "")), RigFormat::kPose2Sim);
  EXPECT_EQ(detect_rig_format(temp_file("a.cfg", "[cam_1]\nname = \"x\"\n")), RigFormat::kPose2Sim);
  EXPECT_EQ(detect_rig_format(temp_file("a.json", R"({"0": {"K": [], "RT": []}})")), RigFormat::k4da);
  EXPECT_EQ(detect_rig_format(temp_file("b.json", R"({"0": {"R": [], "T": [], "fx": 1}})")), RigFormat::kVoxelPose);
  EXPECT_EQ(detect_rig_format(temp_file("c.calib", R"({"calibDataSource": "x", "cameras": []})")),
            RigFormat::kPanoptic);
  EXPECT_ERROR(detect_rig_format(temp_file("d.json", R"({"0": {"foo": 1}})")), "d.json",
               "unrecognised JSON calibration");
  EXPECT_ERROR(detect_rig_format(temp_file("e.json", "{")), "e.json", "invalid JSON");
}

TEST(RigFormats, LoadRigPicksTheImporter) {
  ES_REQUIRE_DATA(shelf, "shelf-dev/calibration.json");
  ES_REQUIRE_DATA(pose2sim, "pose2sim-demo/calibration/Calib_qualisys.toml");
  ES_REQUIRE_DATA(panoptic, "panoptic/160906_band1/calibration_160906_band1.json");
  expect_same(load_rig(shelf), import_4da(shelf), 0);
  expect_same(load_rig(pose2sim), import_pose2sim(pose2sim), 0);
  RigLoadOptions opt;
  opt.panoptic.names = {"00_03", "00_06", "00_12", "00_13", "00_23"};
  const Rig five = load_rig(panoptic, opt);
  expect_same(five, import_panoptic(panoptic, opt.panoptic), 0);
  EXPECT_EQ(five.size(), 5u);
  EXPECT_EQ(load_rig(panoptic).size(), 31u);
}

}  // namespace
}  // namespace edgescene
