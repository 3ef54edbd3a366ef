// CLI tests of the sensor's subcommands (need the converted networks: scripts/fetch_models).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sensor/model_files.hpp"
#include "test_data.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kSamples = "/usr/share/doc/opencv-doc/examples/data";

#define REQUIRE_MODELS()                                                              \
  ES_REQUIRE_FILE(det_model, edgescene::test::model_path("centernet"));              \
  ES_REQUIRE_FILE(pose_model, edgescene::test::model_path("movenet-lightning"))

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
  const fs::path out = fs::path(EDGESCENE_BINARY_DIR) / "test_cmd_sensor_messi";
  fs::remove_all(out);
  const auto r = edgescene::test::run_cli("sensor --input " + image.string() + " --out " + out.string() + " --json");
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
    if (p["box"][3].get<double>() - p["box"][1].get<double>() > (*player)["box"][3].get<double>() - (*player)["box"][1].get<double>()) player = &p;
  ASSERT_EQ((*player)["keypoints"].size(), 17u);
  int valid = 0;
  for (const auto& k : (*player)["keypoints"]) valid += k["conf"].get<double>() > 0;
  EXPECT_GE(valid, 14);
  EXPECT_EQ((*player)["keypoints"][0]["name"].get<std::string>(), "nose");
  EXPECT_TRUE(fs::exists(out / "poses.json"));
  EXPECT_TRUE(fs::exists(out / "overlay_00000.png"));
}

TEST(CmdSensor, FivePeoplePcdGivesDepth) {
  REQUIRE_MODELS();
  ES_REQUIRE_DATA(pcd, "rgbd/pcl-five-people/five_people.pcd");
  const auto r = edgescene::test::run_cli("sensor --input " + pcd.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  int with_depth = 0;
  for (const auto& p : j["poses"][0]["persons"])
    for (const auto& k : p["keypoints"]) with_depth += k["depth"].get<double>() > 0;
  EXPECT_GE(j["persons"].get<int>(), 3);
  EXPECT_GE(with_depth, 15);
  EXPECT_NE(r.err.find("K fitted"), std::string::npos);
}

TEST(CmdSensor, BadInputFails) {
  const auto r = edgescene::test::run_cli("sensor --input /nonexistent/video.avi --json");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("/nonexistent/video.avi"), std::string::npos) << r.err;
}

}  // namespace
