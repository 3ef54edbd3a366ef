// CLI tests of the sensor's subcommands (need the converted networks: scripts/fetch_models).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/semantic_classes.hpp"
#include "eval/datasets/pointcloud_io.hpp"
#include "sensor/model_files.hpp"
#include "test_data.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kSamples = "/usr/share/doc/opencv-doc/examples/data";

#define REQUIRE_MODELS()                                                \
  ES_REQUIRE_FILE(det_model, edgescene::test::model_path("centernet")); \
  ES_REQUIRE_FILE(pose_model, edgescene::test::model_path("movenet-lightning"))

// `sensor --input INPUT --out <build>/OUT_NAME EXTRA --json` in a fresh output folder.
struct SensorRun {
  fs::path out;
  edgescene::test::CliResult cli;
};
SensorRun run_sensor(const fs::path& input, const std::string& out_name, const std::string& extra = "") {
  SensorRun r{::edgescene::test::binary_dir() / out_name, {}};
  fs::remove_all(r.out);
  r.cli = edgescene::test::run_cli("sensor --input " + input.string() + " --out " + r.out.string() + " " + extra +
                                   " --json");
  return r;
}

TEST(CmdBenchCnn, JsonHasTheDesignKeys) {
  REQUIRE_MODELS();
  const auto r = edgescene::test::run_cli("bench cnn --runs 1 --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);  // exactly one JSON object on stdout
  ASSERT_TRUE(j["models"].is_array());
  ASSERT_GE(j["models"].size(), 2u);
  for (const auto& m : j["models"]) {
    for (const char* k : {"name", "input", "backend", "file"}) EXPECT_TRUE(m[k].is_string()) << k;
    EXPECT_GT(m["ms"].get<double>(), 0);
  }
  for (const char* k : {"pose_batch_ms", "pose_single_ms", "pose_batch_min_ms"}) {
    ASSERT_TRUE(j[k].is_object()) << k;
    for (int n = 1; n <= 6; ++n) EXPECT_GT(j[k][std::to_string(n)].get<double>(), 0) << k << " " << n;
  }
  const double ratio = j["pose_batch_ratio_6_1"].get<double>();
  EXPECT_NEAR(ratio, j["pose_batch_ms"]["6"].get<double>() / j["pose_batch_ms"]["1"].get<double>(), 1e-9);
  EXPECT_EQ(j["acceptance"]["met"].get<bool>(), ratio <= 3.0);
  EXPECT_EQ(j["runs"].get<int>(), 1);
  EXPECT_TRUE(j["load_avg_start"].is_number());
}

TEST(CmdBenchCnn, BadOptionsFail) {
  EXPECT_NE(edgescene::test::run_cli("bench cnn --runs 0 --json").rc, 0);
  EXPECT_NE(edgescene::test::run_cli("bench cnn --backend nonsense").rc, 0);
  const auto r = edgescene::test::run_cli("bench cnn --runs 1 --models /nonexistent");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("/nonexistent"), std::string::npos) << r.err;
}

TEST(CmdSensor, MessiJsonAndOverlay) {
  REQUIRE_MODELS();
  ES_REQUIRE_FILE(image, kSamples / "messi5.jpg");
  const auto [out, r] = run_sensor(image, "test_cmd_sensor_messi");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["frames"].get<int>(), 1);
  ASSERT_EQ(j["poses"].size(), 1u);
  const auto& persons = j["poses"][0]["persons"];
  ASSERT_GE(persons.size(), 1u);
  EXPECT_EQ(j["persons"].get<std::size_t>(), persons.size());
  // The player: the tallest skeleton, 17 named keypoints, most of them confident.
  const json* player = &persons[0];
  for (const auto& p : persons)
    if (p["box"][3].get<double>() - p["box"][1].get<double>() >
        (*player)["box"][3].get<double>() - (*player)["box"][1].get<double>())
      player = &p;
  ASSERT_EQ((*player)["keypoints"].size(), 17u);
  int valid = 0;
  for (const auto& k : (*player)["keypoints"]) valid += k["conf"].get<double>() > 0;
  EXPECT_GE(valid, 14);
  EXPECT_EQ((*player)["keypoints"][0]["name"].get<std::string>(), "nose");
  EXPECT_TRUE(fs::exists(out / "poses.json"));
  EXPECT_TRUE(fs::exists(out / "overlay_00000.png"));
}

// The PLYs a run wrote are in the world frame (z up, floor z = 0), so the points at z ≈ 0 are the floor
// only if the extrinsics are right, and they must carry the floor label.
struct PlyFloor {
  std::size_t files = 0, points = 0, near = 0, near_floor = 0, labelled = 0, labelled_off = 0;
};

PlyFloor ply_floor(const fs::path& dir) {
  PlyFloor q;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".ply") continue;
    const edgescene::eval::PointCloudData c = edgescene::eval::read_point_cloud(e.path());
    ++q.files;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const bool floor = c.labels.at(i) == edgescene::semantic::kFloor;
      const double z = c.points[i].z();
      ++q.points;
      if (std::abs(z) < 0.03) ++q.near, q.near_floor += floor;
      if (floor) ++q.labelled, q.labelled_off += std::abs(z) > 0.10;
    }
  }
  std::printf(
      "[ measured ] %zu PLYs, %zu points: %zu of %zu within 3 cm of z = 0 labelled floor, %zu of %zu floor labels > 10 "
      "cm off\n",
      q.files, q.points, q.near_floor, q.near, q.labelled_off, q.labelled);
  return q;
}

TEST(CmdSensor, FivePeoplePcdGivesDepthAndAFloorCalibratedCloud) {
  REQUIRE_MODELS();
  ES_REQUIRE_DATA(pcd, "rgbd/pcl-five-people/five_people.pcd");
  const auto [out, r] = run_sensor(pcd, "test_cmd_sensor_five_people");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  int with_depth = 0;
  for (const auto& p : j["poses"][0]["persons"])
    for (const auto& k : p["keypoints"]) with_depth += k["depth"].get<double>() > 0;
  EXPECT_GE(j["persons"].get<int>(), 3);
  EXPECT_GE(with_depth, 15);
  EXPECT_NE(r.err.find("K fitted"), std::string::npos);
  // No extrinsics in a PCD: the floor of the frame (RANSAC over upward-facing pixels) gives them.
  EXPECT_EQ(j["extrinsics"].get<std::string>().rfind("RANSAC floor", 0), 0u) << j["extrinsics"];
  EXPECT_EQ(j["clouds"].get<int>(), 1);
  EXPECT_TRUE(j["poses"][0]["cloud"].is_object());
  const PlyFloor q = ply_floor(out);
  ASSERT_EQ(q.files, 1u);
  EXPECT_EQ(q.points, j["cloud_points"].get<std::size_t>());
  EXPECT_EQ(q.labelled, j["cloud_floor_points"].get<std::size_t>());
  ASSERT_GE(q.near, 500u);                                       // measured 2163
  EXPECT_GE(double(q.near_floor) / double(q.near), 0.90);        // measured 100 %
  EXPECT_LE(double(q.labelled_off) / double(q.labelled), 0.10);  // measured 2.1 %
}

TEST(CmdSensor, PosedRgbdFolderWritesWorldFrameCloudsWithTheFloorLabelled) {
  REQUIRE_MODELS();
  ES_REQUIRE_DATA(dir, "rgbd/icl-nuim-slambook");
  const auto [out, r] = run_sensor(dir, "test_cmd_sensor_icl", "--cloud-period 0");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["extrinsics"].get<std::string>().rfind("sequence poses, floor calibrated", 0), 0u) << j["extrinsics"];
  EXPECT_EQ(j["clouds"].get<int>(), 5);  // --cloud-period 0: every frame
  const PlyFloor q = ply_floor(out);
  EXPECT_EQ(q.files, 5u);
  ASSERT_GE(q.near, 300u);                                       // measured 733
  EXPECT_GE(double(q.near_floor) / double(q.near), 0.90);        // measured 100 %
  EXPECT_LE(double(q.labelled_off) / double(q.labelled), 0.15);  // measured 8.5 %
}

TEST(CmdSensor, TumLayoutGivesTheSameCloudsAsTheSlambookLayout) {
  // The ICL-NUIM frames rewritten in the TUM RGB-D benchmark layout (rgb.txt, depth.txt with stamps
  // 5 ms off the colour ones, groundtruth.txt, intrinsics.txt): the same poses and depth, so the same
  // extrinsics and clouds as the slambook layout.
  REQUIRE_MODELS();
  ES_REQUIRE_DATA(dir, "rgbd/icl-nuim-slambook");
  const fs::path tum = ::edgescene::test::binary_dir() / "test_cmd_sensor_tum";
  fs::remove_all(tum);
  fs::create_directories(tum / "rgb");
  fs::create_directories(tum / "depth");
  std::ofstream rgb(tum / "rgb.txt"), depth(tum / "depth.txt"), gt(tum / "groundtruth.txt");
  rgb << "# color images\n";
  std::ifstream poses(dir / "pose.txt");
  std::string pose;
  for (int i = 1; i <= 5 && std::getline(poses, pose); ++i) {
    const double t = 1305031102.0 + 0.1 * i;
    char stamp[32], dstamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", t);
    std::snprintf(dstamp, sizeof dstamp, "%.6f", t + 0.005);
    fs::copy_file(dir / "color" / (std::to_string(i) + ".png"), tum / "rgb" / (std::string(stamp) + ".png"));
    fs::copy_file(dir / "depth" / (std::to_string(i) + ".png"), tum / "depth" / (std::string(dstamp) + ".png"));
    rgb << stamp << " rgb/" << stamp << ".png\n";
    depth << dstamp << " depth/" << dstamp << ".png\n";
    gt << stamp << " " << pose << "\n";
  }
  rgb.close(), depth.close(), gt.close();
  std::ofstream(tum / "intrinsics.txt") << "481.2 -480.0 319.5 239.5 0.0002\n";
  const auto [out_tum, a] = run_sensor(tum, "test_cmd_sensor_tum_out", "--cloud-period 0");
  const auto [out_sb, b] = run_sensor(dir, "test_cmd_sensor_slambook_out", "--cloud-period 0");
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  const json ja = json::parse(a.out), jb = json::parse(b.out);
  EXPECT_EQ(ja["frames"].get<int>(), 5);
  EXPECT_EQ(ja["extrinsics"], jb["extrinsics"]);
  EXPECT_EQ(ja["clouds"].get<int>(), 5);
  EXPECT_EQ(ja["cloud_points"], jb["cloud_points"]);
  EXPECT_EQ(ja["cloud_floor_points"], jb["cloud_floor_points"]);
  EXPECT_EQ(ja["poses"][1]["stamp"].get<long long>(), 1305031102200000000LL);  // the colour image's own stamp
  const PlyFloor q = ply_floor(out_tum);
  EXPECT_EQ(q.files, 5u);
  EXPECT_GE(double(q.near_floor) / double(q.near), 0.90);
}

TEST(CmdSensor, BadInputFails) {
  const auto r = edgescene::test::run_cli("sensor --input /nonexistent/video.avi --json");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("/nonexistent/video.avi"), std::string::npos) << r.err;
}

TEST(CmdSensor, RigFileGivesThisSensorsCalibration) {
  REQUIRE_MODELS();
  ES_REQUIRE_DATA(pcd, "rgbd/pcl-five-people/five_people.pcd");
  // A level Kinect 1.34 m up at (10, 20), looking along world +x.
  const fs::path rig = ::edgescene::test::binary_dir() / "test_cmd_sensor_rig.yaml";
  std::ofstream(rig) << "cameras:\n  - id: kinect\n    kind: rgbd\n    image_size: [640, 480]\n"
                        "    K: [[525, 0, 319.5], [0, 525, 239.5], [0, 0, 1]]\n"
                        "    T_world_camera: [[0, 0, 1, 10], [-1, 0, 0, 20], [0, -1, 0, 1.34], [0, 0, 0, 1]]\n";
  const auto [out, r] = run_sensor(pcd, "test_cmd_sensor_rig_out", "--rig " + rig.string() + " --id kinect");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string base = "sensor --input " + pcd.string() + " --rig " + rig.string();
  const json j = json::parse(r.out);
  EXPECT_EQ(j["extrinsics"].get<std::string>(), "rig " + rig.string());
  const edgescene::eval::PointCloudData c = edgescene::eval::read_point_cloud(out / "cloud_00000.ply");
  ASSERT_GT(c.points.size(), 1000u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) mean += p.cast<double>();
  mean /= double(c.points.size());
  EXPECT_GT(mean.x(), 11.5);  // the room lies 1.8–9.8 m in front of the camera
  EXPECT_NEAR(mean.y(), 20, 3);
  // A camera the rig does not have, or of another size than the input: clear errors.
  auto bad = edgescene::test::run_cli(base + " --id no_such_camera");
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.err.find("no_such_camera"), std::string::npos) << bad.err;
  ES_REQUIRE_FILE(image, kSamples / "messi5.jpg");
  bad = edgescene::test::run_cli("sensor --input " + image.string() + " --rig " + rig.string() + " --id kinect");
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.err.find("640x480"), std::string::npos) << bad.err;
}

}  // namespace
