#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "eval/datasets/pointcloud_io.hpp"
#include "test_data.hpp"

namespace {

std::string run(const std::string& args, int* rc, bool merge_stderr = false) {
  const std::string cmd =
      edgescene::test::cli_binary().string() + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  *rc = p ? pclose(p) : -1;
  return out;
}

TEST(CmdMap, BuildsTheIclNuimMapAndExportsAReadablePly) {
  ES_REQUIRE_DATA(dir, "rgbd/icl-nuim-slambook");
  const auto tmp = std::filesystem::temp_directory_path();
  const auto ply = tmp / "es_test_map.ply", snap = tmp / "es_test_map.esmap";
  int rc = 0;
  const std::string out = run(
      "map build --rgbd " + dir.string() + " --out " + ply.string() + " --snapshot " + snap.string() + " --json", &rc);
  ASSERT_EQ(rc, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["frames"], 5);
  EXPECT_GT(j["voxels"].get<int>(), 2000);
  EXPECT_EQ(j["nonfinite"], 0);
  // The PLY opened and counted: one vertex per exported voxel, labels and colours present.
  const edgescene::eval::PointCloudData c = edgescene::eval::read_ply(ply);
  EXPECT_EQ(c.points.size(), j["exported"].get<std::size_t>());
  EXPECT_GT(c.points.size(), 2000u);
  ASSERT_EQ(c.labels.size(), c.points.size());
  ASSERT_EQ(c.colors.size(), c.points.size());
  std::size_t floor = 0;
  for (std::size_t i = 0; i < c.labels.size(); ++i) {
    ASSERT_TRUE(c.points[i].allFinite());
    EXPECT_NE(c.labels[i], 10);  // never person
    if (c.labels[i] == 2) {
      ++floor;
      EXPECT_EQ(c.colors[i], (std::array<std::uint8_t, 3>{158, 158, 158}));
    }
  }
  EXPECT_GT(floor, 100u);
  EXPECT_EQ(j["classes"]["floor"].get<std::size_t>(), floor);
  // The snapshot starts with its magic and is not empty.
  std::ifstream f(snap, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic, 8), "ESVOXMAP");
  EXPECT_GT(std::filesystem::file_size(snap), 10000u);

  // The prior option: the exported map as the prior of a second build contains at least as many voxels.
  const auto ply2 = tmp / "es_test_map2.ply";
  const std::string out2 =
      run("map build --rgbd " + dir.string() + " --prior " + ply.string() + " --out " + ply2.string() + " --json", &rc);
  ASSERT_EQ(rc, 0) << out2;
  const nlohmann::json j2 = nlohmann::json::parse(out2);
  EXPECT_EQ(j2["prior"]["points"].get<std::size_t>(), c.points.size());
  EXPECT_GE(j2["exported"].get<std::size_t>(), j["exported"].get<std::size_t>());
  for (const auto& p : {ply, ply2, snap}) std::filesystem::remove(p);
}

TEST(CmdMap, MissingFolderFailsWithAMessage) {
  int rc = 0;
  const std::string out = run("map build --rgbd /no/such/dir --out /tmp/x.ply", &rc, true);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("no depth/ folder"), std::string::npos) << out;
}

TEST(CmdBenchMap, JsonHasTheDesignKeysAndConsistentRatios) {
  int rc = 0;
  const std::string out = run("bench map --json --reps 2 --rgbd /no/such/dir", &rc);
  ASSERT_EQ(rc, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  for (const char* k : {"ours_ms", "points_only_ms", "floor_ms", "octomap_ms", "octomap_discretize_ms", "ratio_octomap",
                        "ratio_floor", "bytes_per_voxel"}) {
    ASSERT_TRUE(j.contains(k)) << k;
    EXPECT_GT(j[k].get<double>(), 0.0) << k;
  }
  EXPECT_NEAR(j["ratio_octomap"].get<double>(), j["octomap_discretize_ms"].get<double>() / j["ours_ms"].get<double>(),
              1e-9);
  EXPECT_NEAR(j["ratio_floor"].get<double>(), j["ours_ms"].get<double>() / j["floor_ms"].get<double>(), 1e-9);
  EXPECT_EQ(j["frame"]["width"], 848);
  EXPECT_EQ(j["frame"]["height"], 480);
  EXPECT_GT(j["frame"]["points"].get<int>(), 10000);
  EXPECT_GT(j["voxels"].get<int>(), 1000);
  EXPECT_GT(j["frame"]["person_points"].get<int>(), 0);  // the standing person is seen and kept out
  // Every hash table saw the same hits: the measured workload is the same.
  ASSERT_GE(j["hash_tables"].size(), 2u);
  for (const auto& h : j["hash_tables"]) EXPECT_EQ(h["hits"], j["hash_tables"][0]["hits"]);
}

}  // namespace
