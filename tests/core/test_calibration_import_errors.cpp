// Calibration importers: a clear error naming the file, the camera and the problem for every broken input.
#include <gtest/gtest.h>

#include "core/calibration_import.hpp"
#include "core/rig_test_util.hpp"

namespace edgescene {
namespace {

using test::rig_temp_file;

const char* k4daCam =
    R"({"0": {"K": [1000, 0, 500, 0, 1000, 380, 0, 0, 1], "RT": [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 3], "imgSize": [1032, 776]}})";

TEST(ImportFailures, ClearMessagesForBrokenFiles) {
  // The valid fixture loads.
  const Rig ok = import_4da(rig_temp_file("ok.json", k4daCam));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_LT((ok.cameras[0].center() - Eigen::Vector3d(-0.1, -0.2, -3)).norm(), 1e-15);

  EXPECT_ERROR(import_4da("/nonexistent/calibration.json"), "/nonexistent/calibration.json", "cannot open");
  EXPECT_ERROR(import_4da(rig_temp_file("trunc.json", std::string(k4daCam).substr(0, 60))), "trunc.json",
               "invalid JSON");
  EXPECT_ERROR(import_4da(rig_temp_file("nan.json", R"({"0": {"K": [NaN, 0, 500, 0, 1000, 380, 0, 0, 1]}})")),
               "invalid JSON");
  EXPECT_ERROR(import_4da(rig_temp_file("nort.json",
                                        R"({"0": {"K": [1000, 0, 500, 0, 1000, 380, 0, 0, 1], "imgSize": [2, 2]}})")),
               "camera '0'", "missing key 'RT'");
  EXPECT_ERROR(
      import_4da(rig_temp_file(
          "str.json", R"({"7": {"K": [1000, "x", 500, 0, 1000, 380, 0, 0, 1], "RT": [], "imgSize": [2, 2]}})")),
      "camera '7'", "K[1] is not a number");
  EXPECT_ERROR(
      import_4da(rig_temp_file(
          "inf.json",
          R"({"0": {"K": [1e999, 0, 500, 0, 1000, 380, 0, 0, 1], "RT": [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 3], "imgSize": [1032, 776]}})")),
      "inf.json", "invalid JSON", "overflow");
  EXPECT_ERROR(import_4da(rig_temp_file("short.json", R"({"0": {"K": [1000, 0, 500], "RT": [], "imgSize": [2, 2]}})")),
               "K must hold 9 numbers");
  EXPECT_ERROR(
      import_4da(rig_temp_file(
          "rot.json",
          R"({"0": {"K": [1000, 0, 500, 0, 1000, 380, 0, 0, 1], "RT": [1.01, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 3], "imgSize": [1032, 776]}})")),
      "camera '0'", "rotation is not orthonormal");
  EXPECT_ERROR(
      import_4da(rig_temp_file(
          "refl.json",
          R"({"0": {"K": [1000, 0, 500, 0, 1000, 380, 0, 0, 1], "RT": [-1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 3], "imgSize": [1032, 776]}})")),
      "reflection");
  EXPECT_ERROR(
      import_4da(rig_temp_file(
          "sing.json",
          R"({"0": {"K": [0, 0, 500, 0, 1000, 380, 0, 0, 1], "RT": [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 3], "imgSize": [1032, 776]}})")),
      "K is not invertible");
  EXPECT_ERROR(
      import_4da(rig_temp_file(
          "size.json",
          R"({"0": {"K": [1000, 0, 500, 0, 1000, 380, 0, 0, 1], "RT": [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 3], "imgSize": [0, 776]}})")),
      "imgSize must be positive");
  EXPECT_ERROR(import_4da(rig_temp_file("empty.json", "{}")), "non-empty JSON object");
  EXPECT_ERROR(import_voxelpose(rig_temp_file(
                   "vp.json", R"({"0": {"R": [[1,0,0],[0,1,0],[0,0,1]], "T": [[0],[0],[0]], "fx": 1000}})")),
               "camera '0'", "missing key 'fy'");
  EXPECT_ERROR(import_panoptic(rig_temp_file("pan.json", R"({"calibDataSource": "x"})")), "missing key 'cameras'");
  EXPECT_ERROR(import_panoptic(rig_temp_file(
                   "pan2.json", R"({"cameras": [{"name": "00_00", "type": "hd", "resolution": [1920, 1080]}]})")),
               "camera '00_00'", "missing key 'K'");
}

const char* kPose2SimCam = R"([cam_01]
name = "cam_01"
size = [ 1088.0, 1920.0]
matrix = [ [ 1681.2, 0.0, 532.9], [ 0.0, 1681.0, 948.1], [ 0.0, 0.0, 1.0]]
distortions = [ -0.0007, 0.002, 9.5e-06, 1.0e-05]
rotation = [ 1.688, 1.048, -0.419]
translation = [ 0.321, 0.956, 2.890]
fisheye = false

[metadata]
adjusted = false
error = 0.0
)";

TEST(ImportFailures, Pose2SimTomlErrors) {
  const Rig ok = import_pose2sim(rig_temp_file("ok.toml", kPose2SimCam));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok.cameras[0].id, "cam_01");
  EXPECT_DOUBLE_EQ(ok.cameras[0].distortion.p2, 1.0e-05);
  EXPECT_EQ(ok.cameras[0].distortion.k3, 0.0);

  auto edit = [](const std::string& from, const std::string& to) {
    std::string s = kPose2SimCam;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_ERROR(import_pose2sim(rig_temp_file("bad.toml", edit("[cam_01]", "[cam_01"))), "bad.toml",
               "invalid TOML at line 1");
  EXPECT_ERROR(import_pose2sim(rig_temp_file("nan.toml", edit("0.321", "nan"))), "camera 'cam_01'", "translation[0]",
               "not a finite number");
  EXPECT_ERROR(import_pose2sim(rig_temp_file("str.toml", edit("1681.2", "\"big\""))), "matrix[0][0] is not a number");
  EXPECT_ERROR(import_pose2sim(rig_temp_file("nok.toml", edit("matrix =", "matrx ="))), "camera 'cam_01'",
               "missing key 'matrix'");
  EXPECT_ERROR(import_pose2sim(rig_temp_file("fish.toml", edit("fisheye = false", "fisheye = true"))), "fisheye");
  EXPECT_ERROR(import_pose2sim(rig_temp_file("size.toml", edit("1088.0", "1088.5"))), "size must be whole pixels");
  EXPECT_ERROR(import_pose2sim(rig_temp_file("none.toml", "[metadata]\nerror = 0.0\n")), "no cameras");
  EXPECT_ERROR(import_pose2sim("/nonexistent/Calib.toml"), "cannot open");
}

}  // namespace
}  // namespace edgescene
