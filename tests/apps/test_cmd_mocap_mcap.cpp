// `edgescene mocap --mcap` on the real recordings (pose2sim-video): the file, read by the reference
// readers (tests/io/read_mcap.mjs), holds every camera, every sensor's pose lists and one /skeletons
// array per fused frame set whose joints are the poses3d.jsonl output's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "io/mcap_reference.hpp"
#include "sensor/model_files.hpp"
#include "test_data.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

TEST(CmdMocapMcap, TheFileHoldsTheSensorsPoseListsAndTheJsonlSkeletons) {
  ES_REQUIRE_JS();
  ES_REQUIRE_FILE(det_model, edgescene::test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, edgescene::test::model_path("movenet-thunder"));  // mocap's default
  ES_REQUIRE_DATA(calib, "pose2sim-video/calibration/Calib.qca.txt");
  ES_REQUIRE_DATA(videos, "pose2sim-video/videos");
  const fs::path dir = edgescene::test::binary_dir() / ("test_mocap_mcap_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path f = dir / "run.mcap";
  const auto r = edgescene::test::run_cli("mocap --calib " + calib.string() + " --videos " + videos.string() +
                                          " --frames 20 --foxglove-port 0 --out " + dir.string() + " --mcap " +
                                          f.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json s = json::parse(r.out);
  EXPECT_EQ(s["mcap"]["dropped"], 0) << "offline: the output waits, never drops";
  EXPECT_GT(s["foxglove"]["channels"].get<int>(), 0) << "the live server was fed the same channels";
  const json j = edgescene::test::read_mcap("indexed", f, "--skeletons");
  ASSERT_FALSE(j.contains("failed")) << j.dump().substr(0, 2000);
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_EQ(j["tf_children"].size(), s["cameras"].size());
  for (const json& c : s["cameras"]) {
    const std::string id = c["id"];
    EXPECT_TRUE(j["channels"].contains("/" + id + "/camera_info")) << id;
    EXPECT_EQ(j["channels"]["/" + id + "/keypoints"]["count"], s["frames"]) << "one pose list per view and frame";
  }
  // One array per fused frame set, its joints those of the poses3d.jsonl line with the same stamp.
  std::map<std::string, json> lines;
  std::ifstream in(dir / "poses3d.jsonl");
  for (std::string line; std::getline(in, line);) {
    const json l = json::parse(line);
    lines[std::to_string(l["stamp_ns"].get<std::int64_t>())] = l;
  }
  const json& sk = j["skeletons"];
  EXPECT_EQ(static_cast<long>(sk.size()), s["frames"].get<long>() - s["frames_without_result"].get<long>());
  ASSERT_GE(sk.size(), 10u);
  long joints = 0;
  for (const json& m : sk) {
    ASSERT_TRUE(lines.count(m["log_time"])) << m["log_time"];
    ::edgescene::test::expect_skeleton_joints_equal(m["joints"], lines[m["log_time"]]["persons"], &joints);
  }
  EXPECT_GT(joints, 0);
  fs::remove_all(dir);
}

}  // namespace
