// Qualisys .qca.txt import: the real export against Pose2Sim's TOML of the same cameras, by parameters
// and by projection; format detection; a clear error for every broken input.
#include <gtest/gtest.h>

#include <string>

#include "core/calibration_import.hpp"
#include "core/rig_io.hpp"
#include "core/rig_test_util.hpp"
#include "test_data.hpp"

namespace edgescene {
namespace {

using test::rig_temp_file;

TEST(ImportQualisys, RealExportMatchesPose2SimToml) {
  ES_REQUIRE_DATA(qca, "pose2sim-video/calibration/Calib.qca.txt");
  ES_REQUIRE_DATA(toml, "pose2sim-demo/calibration/Calib_qualisys.toml");
  EXPECT_EQ(detect_rig_format(qca), RigFormat::kQualisys);
  const Rig q = import_qualisys(qca);
  const Rig ref = import_pose2sim(toml);
  ASSERT_EQ(q.size(), 4u);
  ASSERT_EQ(ref.size(), 4u);
  for (std::size_t c = 0; c < 4; ++c) {
    const Camera& a = q.cameras[c];
    const Camera& b = ref.cameras[c];
    EXPECT_EQ(a.id, "cam0" + std::to_string(c + 1));
    EXPECT_EQ(a.image_size, Eigen::Vector2i(1088, 1920)) << a.id;
    // The TOML prints K to ~1e-9 px and the distortion to 7 digits.
    EXPECT_LT((a.K() - b.K()).cwiseAbs().maxCoeff(), 1e-6) << a.id;
    const Distortion& da = a.distortion;
    const Distortion& db = b.distortion;
    EXPECT_NEAR(da.k1, db.k1, 1e-9) << a.id;
    EXPECT_NEAR(da.k2, db.k2, 1e-9) << a.id;
    EXPECT_NEAR(da.p1, db.p1, 1e-9) << a.id;
    EXPECT_NEAR(da.p2, db.p2, 1e-9) << a.id;
    // The TOML's Rodrigues vectors carry 8 digits: rotations agree to ~1e-7, centres to a micrometre.
    EXPECT_LT((a.R_camera_world() - b.R_camera_world()).cwiseAbs().maxCoeff(), 1e-6) << a.id;
    EXPECT_LT((a.center() - b.center()).norm(), 1e-5) << a.id;
    // Points 1.5–6 m in front of the camera over the whole image project to the same pixels.
    double worst = 0;
    for (double u = -0.3; u <= 0.3; u += 0.1)
      for (double v = -0.55; v <= 0.55; v += 0.11)
        for (double z : {1.5, 3.0, 6.0}) {
          const Eigen::Vector3d X = b.to_world(Eigen::Vector3d(u * z, v * z, z));
          const auto pa = a.project(X), pb = b.project(X);
          ASSERT_TRUE(pa && pb);
          worst = std::max(worst, (*pa - *pb).norm());
        }
    EXPECT_LT(worst, 0.01) << a.id << ": projections differ by " << worst << " px";
  }
  // `load_rig` (what every command taking a calibration uses) detects the format by content.
  EXPECT_EQ(load_rig(qca).size(), 4u);
  EXPECT_EQ(parse_rig_format("qualisys"), RigFormat::kQualisys);
  EXPECT_EQ(to_string(RigFormat::kQualisys), "qualisys");
}

// One synthetic camera: identity orientation in QTM (looking down −z), 1000 px focal length.
std::string qca(const std::string& camera_attrs, const std::string& body) {
  return "<?xml version='1.0'?>\n<calibration><cameras><camera serial=\"c1\" " + camera_attrs + ">" + body +
         "</camera></cameras></calibration>\n";
}
const std::string kFov = R"(<fov_video left="64" top="0" right="703" bottom="479"/>)";
const std::string kIntrinsic =
    R"(<intrinsic focalLengthU="64000" focalLengthV="64000" centerPointU="24480" centerPointV="15360" radialDistortion1="0.64" radialDistortion2="0" radialDistortion3="0" tangentalDistortion1="0" tangentalDistortion2="0"/>)";
const std::string kTransform =
    R"(<transform r11="1" r12="0" r13="0" r21="0" r22="1" r23="0" r31="0" r32="0" r33="1" x="1000" y="-2000" z="3000"/>)";

TEST(ImportQualisys, SyntheticCameraConvention) {
  const Rig rig = import_qualisys(rig_temp_file("one.qca.txt", qca("model=\"none\"", kFov + kIntrinsic + kTransform)));
  ASSERT_EQ(rig.size(), 1u);
  const Camera& c = rig.cameras[0];
  EXPECT_EQ(c.image_size, Eigen::Vector2i(640, 480));
  EXPECT_DOUBLE_EQ(c.K()(0, 0), 1000);
  EXPECT_DOUBLE_EQ(c.K()(0, 2), 382.5 - 64);  // the sensor's sub-pixels, shifted into the video window
  EXPECT_DOUBLE_EQ(c.K()(1, 2), 240);
  EXPECT_DOUBLE_EQ(c.distortion.k1, 0.01);
  EXPECT_LT((c.center() - Eigen::Vector3d(1, -2, 3)).norm(), 1e-12);
  // QTM's camera looks down its −z: a point below it (world −z) is in front, on the principal point.
  const auto px = c.project(Eigen::Vector3d(1, -2, 1));
  ASSERT_TRUE(px);
  EXPECT_LT((*px - Eigen::Vector2d(318.5, 240)).norm(), 1e-9);
  EXPECT_FALSE(c.project(Eigen::Vector3d(1, -2, 5)));  // behind
  // QTM's y is up, OpenCV's down: a point further along world +y lands higher in the image.
  const auto up = c.project(Eigen::Vector3d(1, -1.9, 1));
  ASSERT_TRUE(up);
  EXPECT_LT(up->y(), 240);
  // Marker-only cameras have no video: skipped.
  const Rig none = import_qualisys(rig_temp_file(
      "two.qca.txt", "<calibration><cameras><camera serial=\"m\" model=\"Miqus M3\">" + kFov + kIntrinsic + kTransform +
                         "</camera><camera serial=\"v\" model=\"Miqus Video\">" + kFov + kIntrinsic + kTransform +
                         "</camera></cameras></calibration>"));
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none.cameras[0].id, "v");
}

TEST(ImportQualisys, ClearErrors) {
  EXPECT_ERROR(import_qualisys("/nonexistent/Calib.qca.txt"), "/nonexistent/Calib.qca.txt", "cannot open");
  EXPECT_ERROR(import_qualisys(rig_temp_file("trunc.qca.txt", qca("", kFov + kIntrinsic + kTransform).substr(0, 120))),
               "trunc.qca.txt", "invalid XML");
  EXPECT_ERROR(import_qualisys(rig_temp_file("root.qca.txt", "<?xml version='1.0'?><other/>")),
               "no <calibration> root");
  EXPECT_ERROR(import_qualisys(rig_temp_file("nocams.qca.txt", "<calibration/>")), "missing <cameras>");
  EXPECT_ERROR(import_qualisys(rig_temp_file("empty.qca.txt", "<calibration><cameras/></calibration>")), "no cameras");
  EXPECT_ERROR(import_qualisys(rig_temp_file("nofov.qca.txt", qca("", kIntrinsic + kTransform))), "camera 'c1'",
               "missing <fov_video>");
  EXPECT_ERROR(import_qualisys(rig_temp_file("noin.qca.txt", qca("", kFov + kTransform))), "camera 'c1'",
               "missing <intrinsic>");
  EXPECT_ERROR(import_qualisys(rig_temp_file("notf.qca.txt", qca("", kFov + kIntrinsic))), "missing <transform>");
  std::string no_fu = kIntrinsic;
  no_fu.replace(no_fu.find("focalLengthU"), 12, "focalLengthX");
  EXPECT_ERROR(import_qualisys(rig_temp_file("nofu.qca.txt", qca("", kFov + no_fu + kTransform))), "camera 'c1'",
               "no attribute 'focalLengthU'");
  std::string bad_x = kTransform;
  bad_x.replace(bad_x.find("\"1000\""), 6, "\"1e3mm\"");
  EXPECT_ERROR(import_qualisys(rig_temp_file("badx.qca.txt", qca("", kFov + kIntrinsic + bad_x))),
               "'x' is not a number");
  std::string skewed = kTransform;
  skewed.replace(skewed.find("r11=\"1\""), 7, "r11=\"2\"");
  EXPECT_ERROR(import_qualisys(rig_temp_file("rot.qca.txt", qca("", kFov + kIntrinsic + skewed))), "not orthonormal");
  EXPECT_ERROR(
      import_qualisys(rig_temp_file("vrot.qca.txt", qca("viewrotation=\"90\"", kFov + kIntrinsic + kTransform))),
      "viewrotation 90 is not supported");
  EXPECT_ERROR(import_qualisys(rig_temp_file(
                   "noserial.qca.txt", "<calibration><cameras><camera>" + kFov + "</camera></cameras></calibration>")),
               "no serial");
  const std::string fov0 = R"(<fov_video left="10" top="0" right="9" bottom="479"/>)";
  EXPECT_ERROR(import_qualisys(rig_temp_file("fov.qca.txt", qca("", fov0 + kIntrinsic + kTransform))),
               "must be positive");
}

}  // namespace
}  // namespace edgescene
