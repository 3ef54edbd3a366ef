// `edgescene eval pose2sim` side by side with Pose2Sim's own 3D (pose-3d/*.trc in the demo folder).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "test_data.hpp"

namespace {

using nlohmann::json;

json run_eval(const std::string& dir, const std::string& flags = "") {
  const auto r = edgescene::test::run_cli("eval pose2sim --data " + dir + " --json " + flags);
  EXPECT_EQ(r.rc, 0) << r.err;
  return json::parse(r.out);
}

TEST(CmdEvalPose2Sim, ReportsTheSideBySideWithPose2Sim) {
  ES_REQUIRE_DATA(dir, "pose2sim-demo/pose-3d");
  const json j = run_eval(dir.parent_path().string());
  ASSERT_TRUE(j.contains("pose2sim_comparison"));
  const json& cmp = j["pose2sim_comparison"];
  ASSERT_EQ(cmp.size(), 2u);
  const json absolute = run_eval(dir.parent_path().string(), "--absolute-bone-priors")["pose2sim_comparison"];
  ASSERT_EQ(absolute.size(), 2u);
  std::set<int> tracks;
  for (const json& p : cmp) {
    SCOPED_TRACE(p["peer_person"].get<std::string>());
    ASSERT_GE(p["track"].get<int>(), 0);
    tracks.insert(p["track"].get<int>());
    EXPECT_GE(p["frames"].get<int>(), 95);
    EXPECT_GT(p["reprojection_samples"].get<long>(), 1000);
    // The folder's README measures Pose2Sim's own reprojection median the same way: 12.5 / 10.3 px.
    const double peer = p["reprojection_median_px"]["peer"].get<double>();
    EXPECT_NEAR(peer, p["peer_person"] == "P1" ? 12.5 : 10.3, 0.5);
    EXPECT_LT(p["distance_median_m"].get<double>(), p["distance_p90_m"].get<double>() + 1e-9);
    EXPECT_EQ(p["bones"].size(), 10u);
    // Both participants are fitted at least as well as by Pose2Sim (docs/pose.md "Body model": the
    // limb check against each track's own lengths, the 20 px view gate), and better than with the
    // absolute priors; every bone within 1.5 cm of the peer's mean.
    const double ours = p["reprojection_median_px"]["ours"].get<double>();
    EXPECT_LE(ours, peer) << p["peer_person"];
    for (const json& a : absolute) {
      if (a["peer_person"] != p["peer_person"]) continue;
      EXPECT_LT(ours, a["reprojection_median_px"]["ours"].get<double>() - 1.0);
    }
    const double tolerance = 0.015;
    for (auto& [name, b] : p["bones"].items())
      EXPECT_NEAR(b["ours_m"].get<double>(), b["peer_m"].get<double>(), tolerance) << name;
  }
  EXPECT_EQ(tracks.size(), 2u) << "each participant its own track";
  // Heights per track: the child (P1, 1.21 m) is clearly shorter than the adult (1.72 m).
  const json& bodies = j["track_bodies"];
  const double h1 = bodies[std::to_string(cmp[0]["track"].get<int>())]["height_m"].get<double>();
  const double h2 = bodies[std::to_string(cmp[1]["track"].get<int>())]["height_m"].get<double>();
  EXPECT_LT(h1 + 0.3, h2);
}

TEST(CmdEvalPose2Sim, AbsolutePriorsGiveTheChildAnAdultsLegs) {
  ES_REQUIRE_DATA(dir, "pose2sim-demo/pose-3d");
  const json j = run_eval(dir.parent_path().string(), "--absolute-bone-priors");
  const json& child = j["pose2sim_comparison"][0];
  ASSERT_EQ(child["peer_person"], "P1");
  // The ablation reproduces the failure the body model fixes: thigh > 40 cm against Pose2Sim's ≈ 30 cm.
  EXPECT_GT(child["bones"]["r_thigh"]["ours_m"].get<double>(), 0.40);
  EXPECT_LT(child["bones"]["r_thigh"]["peer_m"].get<double>(), 0.32);
}

TEST(CmdEvalPose2Sim, WithoutPeerResultThereIsNoComparison) {
  ES_REQUIRE_DATA(dir, "pose2sim-demo");
  // A copy of the folder without pose-3d/: the report is left out, the rest stays.
  const auto tmp = std::filesystem::temp_directory_path() / "edgescene_pose2sim_nopeer";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  std::filesystem::create_directory_symlink(dir / "calibration", tmp / "calibration");
  std::filesystem::create_directory_symlink(dir / "pose", tmp / "pose");
  const json j = run_eval(tmp.string());
  EXPECT_FALSE(j.contains("pose2sim_comparison"));
  EXPECT_TRUE(j.contains("track_bodies"));
  std::filesystem::remove_all(tmp);
}

}  // namespace
