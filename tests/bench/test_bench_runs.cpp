// The `bench map` frame part and `bench cloud` as library calls, one repetition each: their counts hold
// the invariants the benchmarks report on.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "bench/cloud_bench.hpp"
#include "bench/map_frame_bench.hpp"
#include "bench/pcl_baseline.hpp"

namespace edgescene::bench {
namespace {

TEST(MapFrameBench, CountsAgreeAcrossMethods) {
  const nlohmann::json j = bench_map_frame(1);
  const nlohmann::json& f = j["frame"];
  EXPECT_EQ(f["width"], 848);
  EXPECT_EQ(f["height"], 480);
  EXPECT_LE(f["points"].get<std::size_t>(), f["raw_points"].get<std::size_t>());
  EXPECT_GT(f["endpoints"].get<std::size_t>(), 1000u);
  EXPECT_EQ(f["floor_visits"], f["visits"]);  // the floor walks what the full traversal walks
  EXPECT_EQ(j["octomap_reps"], 1);
  EXPECT_GT(j["octomap_nodes"].get<std::size_t>(), 0u);
  // The default (crossing tests) and the full traversal are both exact: the same map.
  EXPECT_EQ(j["crossings"]["voxels_exact"], j["voxels"]);
  EXPECT_EQ(j["crossings"]["only_exact"], 0);
  EXPECT_EQ(j["crossings"]["only_default"], 0);
  EXPECT_EQ(j["free_space"]["exact_visits"], f["visits"]);
  ASSERT_GE(j["hash_tables"].size(), 2u);
  for (const auto& h : j["hash_tables"]) {
    EXPECT_EQ(h["hits"], j["hash_tables"][0]["hits"]) << h["name"];
    EXPECT_EQ(h["stored"], j["voxels"]);
    EXPECT_EQ(h["probes"], f["visits"]);  // the probes are the full traversal's voxels
  }
}

TEST(CloudBench, StageCountsShrinkAlongTheChain) {
  CloudBenchOptions o;
  o.reps = 1;
  o.threads = 1;
  const nlohmann::json j = bench_cloud(o);
  EXPECT_EQ(j["pixels"], 848 * 480);
  const auto n = [&](const char* k) { return j[k].get<std::size_t>(); };
  EXPECT_LE(n("points"), n("pixels"));
  EXPECT_LT(n("voxels"), n("points"));
  EXPECT_LE(n("inliers"), n("voxels"));
  EXPECT_LE(n("output_points"), n("inliers"));
  EXPECT_GT(n("output_points"), 0u);
  EXPECT_GT(n("boxes"), 0u);
  EXPECT_TRUE(j["threaded"].is_null());  // threads = 1: the single-threaded run only
  EXPECT_EQ(j["pcl_ms"].is_null(), !pcl_available());
  EXPECT_EQ(bench_cloud(o)["output_points"], j["output_points"]);  // deterministic
}

}  // namespace
}  // namespace edgescene::bench
