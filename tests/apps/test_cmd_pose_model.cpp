// `--pose-model` on the commands that build a sensor: the chosen network is the one run (summary keys,
// bench cnn's files), mocap's default is Thunder, an unknown name fails naming the valid ones.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "sensor/model_files.hpp"
#include "test_data.hpp"

namespace {

using nlohmann::json;

#define REQUIRE_POSE_MODELS()                                                   \
  ES_REQUIRE_FILE(det_model, edgescene::test::model_path("centernet"));         \
  ES_REQUIRE_FILE(lightning, edgescene::test::model_path("movenet-lightning")); \
  ES_REQUIRE_FILE(thunder, edgescene::test::model_path("movenet-thunder"))

TEST(CmdPoseModel, MocapRunsTheChosenModelThunderByDefault) {
  REQUIRE_POSE_MODELS();
  ES_REQUIRE_DATA(calib, "pose2sim-video/calibration/Calib.qca.txt");
  ES_REQUIRE_DATA(videos, "pose2sim-video/videos");
  const std::string base = "mocap --calib " + calib.string() + " --videos " + videos.string() + " --frames 2 --json";
  for (const std::string model : {"", "lightning", "thunder"}) {
    const auto r = edgescene::test::run_cli(base + (model.empty() ? "" : " --pose-model " + model));
    ASSERT_EQ(r.rc, 0) << r.err;
    const json s = json::parse(r.out);
    EXPECT_EQ(s["pose_model"], model.empty() ? "thunder" : model);
    // Two frame sets of four views with the two participants in each: at least 2 · 4 · 2 crops.
    EXPECT_GE(s["pose_crops"].get<long>(), 16) << model;
    EXPECT_GT(s["pose_cpu_ms_per_crop"].get<double>(), 0) << model;
    EXPECT_GT(s["pose_ms_per_crop"].get<double>(), 0) << model;
    EXPECT_LE(s["ms_split"]["pose"].get<double>(), s["ms_split"]["cnn"].get<double>())
        << "pose is part of the CNN time";
  }
}

TEST(CmdPoseModel, BenchCnnListsEveryModelAndTimesTheChosenOne) {
  REQUIRE_POSE_MODELS();
  const auto r = edgescene::test::run_cli("bench cnn --runs 1 --backend onnxruntime --pose-model thunder --json");
  if (r.rc != 0 && r.err.find("not built in") != std::string::npos) GTEST_SKIP() << "ONNX Runtime not built in";
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  std::set<std::string> names;
  for (const auto& m : j["models"]) names.insert(m["name"].get<std::string>() + " " + m["input"].get<std::string>());
  for (const char* n : {"centernet 512x512", "movenet-lightning 192x192", "movenet-thunder 256x256"})
    EXPECT_TRUE(names.count(n)) << n;
  EXPECT_EQ(j["pose_model"], "thunder");
  EXPECT_EQ(j["pose_file"], "movenet-thunder.ort.onnx");
  EXPECT_GT(j["pose_batch_ms"]["6"].get<double>(), 0);
}

TEST(CmdPoseModel, UnknownModelFails) {
  for (const char* cmd : {"sensor --input /nonexistent.png", "bench cnn --runs 1", "mocap --calib x --videos y"}) {
    const auto r = edgescene::test::run_cli(std::string(cmd) + " --pose-model blazepose --json");
    EXPECT_NE(r.rc, 0) << cmd;
    EXPECT_NE(r.err.find("blazepose"), std::string::npos) << cmd << ": " << r.err;
  }
}

}  // namespace
