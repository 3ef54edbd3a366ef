// Calibration importers against the data sets' own projection formulas, implemented here
// independently from the raw file numbers.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "core/calibration_import.hpp"
#include "core/rig_io.hpp"
#include "core/rig_test_util.hpp"
#include "test_data.hpp"

namespace edgescene {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

fs::path temp_file(const std::string& name, const std::string& content) { return test::rig_temp_file(name, content); }

Json read_json(const fs::path& p) {
  std::ifstream in(p);
  return Json::parse(in);
}

/// Polar factor by Newton's iteration R ← (R + R⁻ᵀ)/2 (independent of the library's SVD).
Eigen::Matrix3d polar(Eigen::Matrix3d R) {
  for (int i = 0; i < 20; ++i) R = 0.5 * (R + R.inverse().transpose());
  return R;
}

/// OpenCV's distortion, written out from the OpenCV documentation.
Eigen::Vector2d opencv_distort(const Eigen::Vector2d& x, const double d[5]) {
  const double r2 = x.squaredNorm();
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  return {x.x() * radial + 2 * d[2] * x.x() * x.y() + d[3] * (r2 + 2 * x.x() * x.x()),
          x.y() * radial + d[2] * (r2 + 2 * x.y() * x.y()) + 2 * d[3] * x.x() * x.y()};
}

/// Shelf GT joints (metres, Shelf world) of the first `frames` frames of gt.txt.
std::vector<Eigen::Vector3d> shelf_gt_points(const fs::path& gt, int frames) {
  std::ifstream in(gt);
  int J = 0, F = 0;
  in >> J >> F;
  std::vector<Eigen::Vector3d> pts;
  for (int f = 0; f < std::min(frames, F); ++f) {
    int persons = 0;
    in >> persons;
    for (int p = 0; p < persons; ++p) {
      int id = 0;
      in >> id;
      std::vector<double> m(4 * J);
      for (double& v : m) in >> v;
      for (int j = 0; j < J; ++j) pts.emplace_back(m[j], m[J + j], m[2 * J + j]);
    }
  }
  return pts;
}

// ---- 4D Association --------------------------------------------------------------------------------

TEST(Import4da, ShelfMatchesRawFormulaAndCentres) {
  ES_REQUIRE_DATA(calib, "shelf-dev/calibration.json");
  ES_REQUIRE_DATA(gt, "shelf-dev/gt.txt");
  const Rig rig = import_4da(calib);
  const Json raw = read_json(calib);
  ASSERT_EQ(rig.size(), 5u);
  const auto pts = shelf_gt_points(gt, 150);
  ASSERT_GT(pts.size(), 1000u);
  double worst_raw = 0;
  int inside = 0, total = 0;
  for (int c = 0; c < 5; ++c) {
    const std::string id = std::to_string(c);
    const Camera& cam = rig.cameras[static_cast<std::size_t>(c)];
    EXPECT_EQ(cam.id, id);
    EXPECT_EQ(cam.image_size, Eigen::Vector2i(1032, 776));
    EXPECT_TRUE(cam.distortion.is_zero());
    Eigen::Matrix3d K, R;
    Eigen::Vector3d t;
    for (int i = 0; i < 9; ++i) K(i / 3, i % 3) = raw[id]["K"][i].get<double>();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) R(r, k) = raw[id]["RT"][4 * r + k].get<double>();
      t[r] = raw[id]["RT"][4 * r + 3].get<double>();
    }
    EXPECT_LT((cam.K() - K).cwiseAbs().maxCoeff(), 1e-12);
    // Camera centre = −Rᵀt (to the file's 6–8 digits of R).
    EXPECT_LT((cam.center() - (-R.transpose() * t)).norm(), 1e-5) << id;
    EXPECT_LT((cam.t_camera_world() - t).norm(), 1e-12);
    const Eigen::Matrix3d Ro = polar(R);
    EXPECT_LT((cam.R_camera_world() - Ro).cwiseAbs().maxCoeff(), 1e-12);
    for (const auto& X : pts) {
      const auto px = cam.project(X);
      ASSERT_TRUE(px.has_value());
      // The dataset's formula with the exact rotation: identical to 1e-6 px.
      const Eigen::Vector3d h = K * (Ro * X + t);
      EXPECT_LT((*px - h.head<2>() / h.z()).norm(), 1e-6);
      // With the file's R as written (not quite orthonormal): the drift moves pixels slightly.
      const Eigen::Vector3d h_raw = K * (R * X + t);
      worst_raw = std::max(worst_raw, (*px - h_raw.head<2>() / h_raw.z()).norm());
      inside += cam.in_image(*px);
      ++total;
    }
  }
  EXPECT_LT(worst_raw, 1e-3) << "re-orthonormalisation moved a pixel by " << worst_raw;
  // The GT people are inside the shelf scene: nearly all their joints are visible in every view.
  EXPECT_GT(inside, 0.9 * total);
  std::printf("[4da] %d/%d GT projections inside; max shift vs the raw R: %.3g px\n", inside, total, worst_raw);
}

// ---- VoxelPose -------------------------------------------------------------------------------------

/// VoxelPose's project_point_radial (lib/utils/cameras.py) for one point, written out.
Eigen::Vector2d voxelpose_project(const Json& cam, const Eigen::Vector3d& X_mm) {
  Eigen::Matrix3d R;
  Eigen::Vector3d T;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = cam["R"][r][c].get<double>();
    T[r] = cam["T"][r][0].get<double>();
  }
  const Eigen::Vector3d xc = R * (X_mm - T);
  const Eigen::Vector2d y = xc.head<2>() / xc.z();  // VoxelPose adds 1e-5 mm here, a divide-by-zero guard
  const double k[3] = {cam["k"][0][0], cam["k"][1][0], cam["k"][2][0]};
  const double p[2] = {cam["p"][0][0], cam["p"][1][0]};
  const double r2 = y.squaredNorm();
  const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[2] * r2 * r2 * r2;
  const double tan = p[0] * y.y() + p[1] * y.x();
  const Eigen::Vector2d yd = y * (radial + 2 * tan) + Eigen::Vector2d(p[1], p[0]) * r2;
  return {cam["fx"].get<double>() * yd.x() + cam["cx"].get<double>(),
          cam["fy"].get<double>() * yd.y() + cam["cy"].get<double>()};
}

Json voxelpose_camera(const Eigen::Matrix3d& R, const Eigen::Vector3d& T_mm, const Eigen::Matrix3d& K,
                      const double k[3], const double p[2]) {
  Json c;
  c["R"] = {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}};
  c["T"] = {{T_mm.x()}, {T_mm.y()}, {T_mm.z()}};
  c["fx"] = K(0, 0);
  c["fy"] = K(1, 1);
  c["cx"] = K(0, 2);
  c["cy"] = K(1, 2);
  c["k"] = {{k[0]}, {k[1]}, {k[2]}};
  c["p"] = {{p[0]}, {p[1]}};
  return c;
}

TEST(ImportVoxelPose, ShelfFixtureEqualsThe4daRig) {
  ES_REQUIRE_DATA(calib, "shelf-dev/calibration.json");
  ES_REQUIRE_DATA(gt, "shelf-dev/gt.txt");
  // The VoxelPose calibration_shelf.json as the shelf-dev README describes it: the same K and R,
  // T = the camera centre −Rᵀt in millimetres, no distortion.
  const Json raw = read_json(calib);
  Json vp = Json::object();
  for (const auto& [id, c] : raw.items()) {
    Eigen::Matrix3d K, R;
    Eigen::Vector3d t;
    for (int i = 0; i < 9; ++i) K(i / 3, i % 3) = c["K"][i].get<double>();
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) R(r, k) = c["RT"][4 * r + k].get<double>();
      t[r] = c["RT"][4 * r + 3].get<double>();
    }
    const double zero[3] = {0, 0, 0};
    vp[id] = voxelpose_camera(R, -1000.0 * R.transpose() * t, K, zero, zero);
  }
  const Rig a = import_4da(calib);
  const Rig b = import_voxelpose(temp_file("calibration_shelf.json", vp.dump(2)));
  ASSERT_EQ(a.size(), b.size());
  const auto pts = shelf_gt_points(gt, 20);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Camera &ca = a.cameras[i], &cb = b.cameras[i];
    EXPECT_EQ(ca.id, cb.id);
    EXPECT_EQ(ca.image_size, cb.image_size);
    EXPECT_LT((ca.K() - cb.K()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ca.R_camera_world() - cb.R_camera_world()).cwiseAbs().maxCoeff(), 1e-12);
    // 4DA keeps t, VoxelPose keeps the centre; they differ by the drift of the file's R times |t|.
    EXPECT_LT((ca.center() - cb.center()).norm(), 1e-5);
    for (const auto& X : pts) {
      worst = std::max(worst, (*ca.project(X) - *cb.project(X)).norm());
      EXPECT_LT((*cb.project(X) - voxelpose_project(vp[cb.id], 1000.0 * X)).norm(), 2e-3);
    }
  }
  EXPECT_LT(worst, 2e-3);  // measured 4e-4 px
  std::printf("[voxelpose] max pixel difference to the 4DA rig: %.3g px\n", worst);
}

TEST(ImportVoxelPose, DistortedFixtureMatchesVoxelPoseFormula) {
  // Exact rotations and real distortion, so the formula must agree to 1e-6 px.
  Json vp = Json::object();
  Eigen::Matrix3d K;
  K << 1100, 0, 530, 0, 1095, 390, 0, 0, 1;
  const double k[3] = {-0.21, 0.08, -0.012}, p[2] = {1.2e-3, -7e-4};
  for (int c = 0; c < 3; ++c) {
    // Cameras on a 5 m circle, 2.1 m high, looking at (0, 0, 1): rows of R = right, down, forward.
    const Eigen::Vector3d C(5.0 * std::cos(0.4 + 2 * c), 5.0 * std::sin(0.4 + 2 * c), 2.1);
    const Eigen::Vector3d fwd = (Eigen::Vector3d(0, 0, 1) - C).normalized();
    const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d R;
    R.row(0) = right;
    R.row(1) = fwd.cross(right);
    R.row(2) = fwd;
    vp[std::to_string(c)] = voxelpose_camera(R, 1000.0 * C, K, k, p);
  }
  VoxelPoseOptions opt;
  opt.image_size = {1280, 720};
  const Rig rig = import_voxelpose(temp_file("calibration_distorted.json", vp.dump()), opt);
  ASSERT_EQ(rig.size(), 3u);
  int checked = 0;
  for (const Camera& cam : rig.cameras) {
    EXPECT_EQ(cam.image_size, Eigen::Vector2i(1280, 720));
    EXPECT_DOUBLE_EQ(cam.distortion.k3, -0.012);
    EXPECT_DOUBLE_EQ(cam.distortion.p1, 1.2e-3);
    for (double x = -0.75; x <= 0.75; x += 0.125)
      for (double y = -0.75; y <= 0.75; y += 0.125)
        for (double z = 0.3; z <= 1.8; z += 0.3) {
          const Eigen::Vector3d X(x, y, z);
          const auto px = cam.project(X);
          ASSERT_TRUE(px.has_value());
          ASSERT_TRUE(cam.in_image(*px)) << cam.id << " " << X.transpose();
          EXPECT_LT((*px - voxelpose_project(vp[cam.id], 1000.0 * X)).norm(), 1e-6);
          ++checked;
        }
  }
  EXPECT_GT(checked, 1000);
}

// ---- Pose2Sim ------------------------------------------------------------------------------------

/// The numbers of every `key = value` line of each [section] (a minimal reader for this file).
std::map<std::string, std::map<std::string, std::vector<double>>> toml_numbers(const fs::path& p) {
  std::map<std::string, std::map<std::string, std::vector<double>>> out;
  std::ifstream in(p);
  std::string line, section;
  const std::regex num(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)");
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq);
    key.erase(key.find_last_not_of(' ') + 1);
    std::vector<double>& v = out[section][key];
    const std::string value = line.substr(eq + 1);
    for (std::sregex_iterator it(value.begin(), value.end(), num), end; it != end; ++it)
      v.push_back(std::stod(it->str()));
  }
  return out;
}

TEST(ImportPose2Sim, DemoMatchesOpenCvProjection) {
  ES_REQUIRE_DATA(calib, "pose2sim-demo/calibration/Calib_qualisys.toml");
  const Rig rig = import_pose2sim(calib);
  const auto raw = toml_numbers(calib);
  ASSERT_EQ(rig.size(), 4u);
  int checked = 0;
  for (int c = 0; c < 4; ++c) {
    const std::string name = "cam_0" + std::to_string(c + 1);
    const Camera& cam = rig.cameras[static_cast<std::size_t>(c)];
    EXPECT_EQ(cam.id, name);
    EXPECT_EQ(cam.image_size, Eigen::Vector2i(1088, 1920));
    const auto& s = raw.at(name);
    Eigen::Matrix3d K;
    for (int i = 0; i < 9; ++i) K(i / 3, i % 3) = s.at("matrix")[static_cast<std::size_t>(i)];
    const double d[5] = {s.at("distortions")[0], s.at("distortions")[1], s.at("distortions")[2], s.at("distortions")[3],
                         0.0};
    // cv::Rodrigues: R = cos θ I + (1 − cos θ) k kᵀ + sin θ [k]×.
    const Eigen::Vector3d r(s.at("rotation")[0], s.at("rotation")[1], s.at("rotation")[2]);
    const Eigen::Vector3d t(s.at("translation")[0], s.at("translation")[1], s.at("translation")[2]);
    const double th = r.norm();
    const Eigen::Vector3d k = r / th;
    Eigen::Matrix3d kx;
    kx << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
    const Eigen::Matrix3d R =
        std::cos(th) * Eigen::Matrix3d::Identity() + (1 - std::cos(th)) * k * k.transpose() + std::sin(th) * kx;
    // Camera centres 1.7–2.1 m above the floor (README, one decimal: cam_02 is at 1.691 m), equal to −Rᵀt.
    EXPECT_LT((cam.center() - (-R.transpose() * t)).norm(), 1e-12);
    EXPECT_GT(cam.center().z(), 1.65) << name;
    EXPECT_LT(cam.center().z(), 2.15) << name;
    // Points spread over the whole (portrait) image at 1.5–6 m, placed with the raw R, t.
    for (double u = -0.33; u <= 0.33; u += 0.11)
      for (double v = -0.58; v <= 0.58; v += 0.116)
        for (double z : {1.5, 3.0, 6.0}) {
          const Eigen::Vector3d X = R.transpose() * (Eigen::Vector3d(u * z, v * z, z) - t);
          const Eigen::Vector3d xc = R * X + t;
          const Eigen::Vector2d xd = opencv_distort(xc.head<2>() / xc.z(), d);
          const Eigen::Vector2d expect = (K * Eigen::Vector3d(xd.x(), xd.y(), 1)).head<2>();
          const auto px = cam.project(X);
          ASSERT_TRUE(px.has_value());
          EXPECT_LT((*px - expect).norm(), 1e-6);
          ++checked;
        }
  }
  EXPECT_GT(checked, 500);
}

// ---- CMU Panoptic --------------------------------------------------------------------------------

struct PanopticRaw {
  std::string name;
  Eigen::Matrix3d K, R;
  Eigen::Vector3d t;
  double d[5];
  Eigen::Vector2i size;
};

std::vector<PanopticRaw> panoptic_hd(const fs::path& p) {
  std::vector<PanopticRaw> out;
  const Json doc = read_json(p);
  for (const Json& c : doc["cameras"]) {
    if (c["type"] != "hd") continue;
    PanopticRaw r;
    r.name = c["name"];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        r.K(i, j) = c["K"][i][j];
        r.R(i, j) = c["R"][i][j];
      }
      r.t[i] = c["t"][i][0];
    }
    for (int i = 0; i < 5; ++i) r.d[i] = c["distCoef"][i];
    r.size = Eigen::Vector2i(c["resolution"][0].get<int>(), c["resolution"][1].get<int>());
    out.push_back(r);
  }
  return out;
}

/// The joints (cm, Panoptic world) with confidence ≥ 0 of a body3DScene file.
std::vector<Eigen::Vector3d> panoptic_joints(const fs::path& p) {
  std::vector<Eigen::Vector3d> out;
  const Json doc = read_json(p);
  for (const Json& b : doc["bodies"]) {
    const auto& j = b["joints19"];
    for (int i = 0; i < 19; ++i)
      if (j[4 * i + 3].get<double>() >= 0) out.emplace_back(j[4 * i], j[4 * i + 1], j[4 * i + 2]);
  }
  return out;
}

/// Panoptic's model: x = R·X + t (cm), normalise, distort with 5 coefficients, K.
Eigen::Vector2d panoptic_project(const PanopticRaw& c, const Eigen::Vector3d& X_cm) {
  const Eigen::Vector3d x = c.R * X_cm + c.t;
  const Eigen::Vector2d xd = opencv_distort(x.head<2>() / x.z(), c.d);
  return (c.K * Eigen::Vector3d(xd.x(), xd.y(), 1)).head<2>();
}

TEST(ImportPanoptic, HdCamerasMatchRawFormulaInZUpMetres) {
  ES_REQUIRE_DATA(calib, "panoptic/160906_band1/calibration_160906_band1.json");
  ES_REQUIRE_DATA(scene, "panoptic/160906_band1/hdPose3d_stage1_coco19/body3DScene_00000168.json");
  const auto raw = panoptic_hd(calib);
  const auto joints = panoptic_joints(scene);
  ASSERT_EQ(raw.size(), 31u);
  ASSERT_EQ(joints.size(), 53u);  // 3 bodies × 19 joints − 4 missing

  const Rig zup = import_panoptic(calib);  // default: z up, metres
  PanopticOptions native_opt;
  native_opt.to_z_up_metres = false;
  const Rig native = import_panoptic(calib, native_opt);
  ASSERT_EQ(zup.size(), 31u);
  ASSERT_EQ(native.size(), 31u);

  int inside = 0, total = 0;
  double worst = 0;
  for (std::size_t c = 0; c < raw.size(); ++c) {
    const PanopticRaw& r = raw[c];
    const Camera& cam = zup.cameras[c];
    EXPECT_EQ(cam.id, r.name);
    EXPECT_EQ(cam.id, (c < 10 ? "00_0" : "00_") + std::to_string(c));
    EXPECT_EQ(cam.image_size, Eigen::Vector2i(1920, 1080));
    EXPECT_NEAR(cam.R_camera_world().determinant(), 1.0, 1e-12);
    for (const Eigen::Vector3d& X_cm : joints) {
      ++total;
      const Eigen::Vector3d x = r.R * X_cm + r.t;
      // z up, metres: X = (x, z, −y) / 100, written out here independently of the library.
      const Eigen::Vector3d X_m(X_cm.x() / 100, X_cm.z() / 100, -X_cm.y() / 100);
      const auto px = cam.project(X_m);
      const auto px_native = native.cameras[c].project(X_cm);
      ASSERT_EQ(px.has_value(), x.z() > 0);
      ASSERT_EQ(px_native.has_value(), x.z() > 0);
      if (x.z() <= 0) continue;
      const Eigen::Vector2d expect = panoptic_project(r, X_cm);
      worst = std::max({worst, (*px - expect).norm(), (*px_native - expect).norm()});
      inside += expect.x() >= 0 && expect.x() < r.size.x() && expect.y() >= 0 && expect.y() < r.size.y();
    }
  }
  EXPECT_LT(worst, 1e-6);
  // README check: 1452 of 1643 projections inside the 1920×1080 images.
  EXPECT_EQ(total, 1643);
  EXPECT_EQ(inside, 1452);
  std::printf("[panoptic] %d/%d projections inside; max difference to the raw formula %.3g px\n", inside, total, worst);
}

TEST(ImportPanoptic, ZUpWorldPutsHeadsAboveFeet) {
  ES_REQUIRE_DATA(calib, "panoptic/160906_band1/calibration_160906_band1.json");
  ES_REQUIRE_DATA(scene, "panoptic/160906_band1/hdPose3d_stage1_coco19/body3DScene_00000168.json");
  const Eigen::Matrix3d A = panoptic_axes_to_z_up();
  EXPECT_NEAR(A.determinant(), 1.0, 1e-15);
  EXPECT_LT((A * A.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  const Json doc = read_json(scene);
  for (const Json& b : doc["bodies"]) {
    const auto& j = b["joints19"];
    auto joint = [&](int i) {
      return panoptic_to_world(
          Eigen::Vector3d(j[4 * i].get<double>(), j[4 * i + 1].get<double>(), j[4 * i + 2].get<double>()));
    };
    // coco19: 0 neck, 8 lAnkle, 14 rAnkle. Seated people: the neck is ~0.8 m above the ankles.
    for (int ankle : {8, 14}) {
      if (j[4 * ankle + 3].get<double>() < 0) continue;
      EXPECT_GT(joint(0).z() - joint(ankle).z(), 0.5);
      EXPECT_NEAR(joint(ankle).z(), 0.12, 0.1);  // README: ankles at y ≈ −18…−6 cm
    }
  }
  // The HD cameras of the dome look at the people: the scene centre lies in front of every camera.
  const Rig rig = import_panoptic(calib);
  for (const Camera& cam : rig.cameras) EXPECT_GT(cam.to_camera(Eigen::Vector3d(0, 0, 1)).z(), 0) << cam.id;
}

TEST(ImportPanoptic, SelectsNamesInOrderAndTypes) {
  ES_REQUIRE_DATA(calib, "panoptic/160906_band1/calibration_160906_band1.json");
  PanopticOptions opt;
  opt.names = {"00_23", "00_03", "00_06", "00_12", "00_13"};
  const Rig five = import_panoptic(calib, opt);
  ASSERT_EQ(five.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(five.cameras[i].id, opt.names[i]);

  PanopticOptions kin;
  kin.types = {"kinect-color"};
  const Rig kinect = import_panoptic(calib, kin);
  ASSERT_EQ(kinect.size(), 10u);
  for (const Camera& c : kinect.cameras) EXPECT_EQ(c.kind, CameraKind::kRgbd);
  PanopticOptions vga;
  vga.types = {"vga"};
  const Rig v = import_panoptic(calib, vga);
  EXPECT_EQ(v.size(), 479u);
  EXPECT_EQ(v.cameras.front().image_size, Eigen::Vector2i(640, 480));

  opt.names = {"00_03", "99_99"};
  EXPECT_ERROR(import_panoptic(calib, opt), "no camera named '99_99'");
  PanopticOptions none;
  none.types = {"lidar"};
  EXPECT_ERROR(import_panoptic(calib, none), "no camera of the requested types");
}

}  // namespace
}  // namespace edgescene
