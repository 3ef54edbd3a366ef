// End-to-end runs of `edgescene eval shelf` and `eval pose2sim` on the real shared data.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_data.hpp"

namespace {

using nlohmann::json;

TEST(CmdEvalShelf, MatchesOrBeatsFourDAAndWritesEveryFrame) {
  ES_REQUIRE_DATA(dir, "shelf-dev");
  const auto out = std::filesystem::temp_directory_path() / "edgescene_shelf_poses.jsonl";
  const auto r = edgescene::test::run_cli("eval shelf --data " + dir.string() + " --json --out " + out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);  // exactly one JSON document on stdout
  for (const char* k : {"actor1", "actor2", "actor3", "avg"}) ASSERT_TRUE(j["pcp"].contains(k)) << k;
  EXPECT_TRUE(j["pcp"]["actor2"].is_null()) << "actor 2 has no GT in shelf-dev";
  EXPECT_EQ(j["frames"], 150);
  EXPECT_TRUE(j["ms_per_frame"].is_number());
  EXPECT_TRUE(j["id_switches"].is_number_integer());
  // Acceptance: at least 4D Association's shipped output, scored by the same code.
  const json& base = j["baseline_4da"];
  EXPECT_NEAR(base["pcp"]["actor1"].get<double>(), 100.0, 0.01);
  EXPECT_NEAR(base["pcp"]["actor3"].get<double>(), 96.54, 0.01);
  EXPECT_GE(j["pcp"]["actor1"].get<double>(), base["pcp"]["actor1"].get<double>());
  EXPECT_GE(j["pcp"]["actor3"].get<double>(), base["pcp"]["actor3"].get<double>());
  EXPECT_EQ(j["id_switches"], 0);
  // Segment lengths against the ground truth, for ours and 4DA: plausible adult bodies.
  for (const json* d : {&j, &base})
    for (const auto& a : (*d)["actors"]) {
      if (a["actor"] == 2) continue;  // no ground truth
      const json& sw = a["segments"]["shoulder_width"];
      EXPECT_GT(sw["frames"].get<int>(), 50) << a["actor"];
      EXPECT_NEAR(sw["ours_m"].get<double>(), sw["gt_m"].get<double>(), 0.05) << a["actor"];
      EXPECT_NEAR(a["segments"]["l_thigh"]["gt_m"].get<double>(), 0.42, 0.08) << a["actor"];
    }
  // Every lost part is listed, within the frames scored, beyond its limit.
  for (const auto& a : j["actors"]) {
    const double lost = 10.0 * a["frames"].get<int>() * (1 - a["pcp"].get<double>() / 100);
    EXPECT_NEAR(static_cast<double>(a["lost_parts"].size()), lost, 1e-6) << a["actor"];
    for (const auto& l : a["lost_parts"]) {
      EXPECT_LT(l["frame"].get<int>(), 150);
      if (!l["error_m"].is_null()) {
        EXPECT_GT(l["error_m"].get<double>(), l["limit_m"].get<double>());
      }
    }
  }
  // The pose file: one line per input frame, 14 joints per person.
  std::ifstream in(out);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    const json f = json::parse(line);
    EXPECT_EQ(f["frame"], lines);
    for (const auto& p : f["persons"]) {
      EXPECT_TRUE(p["id"].is_number_integer());
      EXPECT_EQ(p["shelf14"].size(), 14u);
    }
    ++lines;
  }
  EXPECT_EQ(lines, 150);
  std::filesystem::remove(out);
}

// Under --head-rule voxelpose both methods get that rule: 4DA's output is no longer scored by its
// own rule (whose check value is 96.54 for actor 3), and the two head scores agree in the JSON.
TEST(CmdEvalShelf, HeadRuleAppliesToBothMethods) {
  ES_REQUIRE_DATA(dir, "shelf-dev");
  const auto r = edgescene::test::run_cli("eval shelf --data " + dir.string() + " --head-rule voxelpose --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["head_rule"], "voxelpose");
  const json& base = j["baseline_4da"];
  EXPECT_GT(std::abs(base["pcp"]["actor3"].get<double>() - 96.54), 0.05) << "4DA still scored by its own rule";
  for (const json* d : {&j, &base})
    for (const auto& a : (*d)["actors"]) EXPECT_NEAR(a["parts"]["head"].get<double>(), 100.0, 5.0) << a["actor"];
}

TEST(CmdEvalShelf, MissingOrBrokenFolderFailsClearly) {
  const auto r = edgescene::test::run_cli("eval shelf --data /nonexistent --json");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("/nonexistent"), std::string::npos) << r.err;
  const auto tmp = std::filesystem::temp_directory_path() / "edgescene_broken_shelf";
  std::filesystem::create_directories(tmp);
  std::ofstream(tmp / "calibration.json") << "{ not json";
  const auto r2 = edgescene::test::run_cli("eval shelf --data " + tmp.string());
  EXPECT_NE(r2.rc, 0);
  EXPECT_NE(r2.err.find("calibration.json"), std::string::npos) << r2.err;
  std::filesystem::remove_all(tmp);
}

TEST(CmdEvalPose2Sim, TracksBothParticipantsWithLowReprojectionError) {
  ES_REQUIRE_DATA(dir, "pose2sim-demo");
  const auto r = edgescene::test::run_cli("eval pose2sim --data " + dir.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["frames"], 100);
  // Two participants seen by all four cameras, plus the person behind cameras 3 and 4 that only
  // cameras 1 and 2 see (docs/pose.md): no fragments, no duplicates.
  EXPECT_EQ(j["tracks"], 3);
  int long_tracks = 0;
  for (auto& [id, n] : j["frames_per_track"].items()) long_tracks += n.get<int>() >= 90;
  EXPECT_EQ(long_tracks, 2);
  EXPECT_LT(j["reprojection_px"]["avg"].get<double>(), 25.0);
}

}  // namespace
