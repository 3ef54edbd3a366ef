// `edgescene eval table1` end to end on a short run: the JSON keys docs/reference/contract.md fixes, and bad options.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_data.hpp"

namespace {

using nlohmann::json;

TEST(CmdEvalTable1, ShortRunHasTheFixedKeys) {
  const auto r = edgescene::test::run_cli("eval table1 --frames 12 --persons 2 --seed 3 --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);  // exactly one JSON document on stdout
  EXPECT_EQ(j["frames"], 12);
  EXPECT_TRUE(j["map_class_accuracy"].is_number());
  ASSERT_EQ(j["rows"].size(), 4u);
  const char* names[] = {"no_feedback", "feedback", "feedback_occlusion", "feedback_occlusion_depth"};
  for (int i = 0; i < 4; ++i) {
    const json& row = j["rows"][i];
    EXPECT_EQ(row["name"], names[i]);
    for (const char* k : {"head", "hips", "knees", "ankles", "shoulders", "elbows", "wrists", "avg"})
      EXPECT_TRUE(row["reproj_px"].contains(k)) << k;
    EXPECT_TRUE(row["mpjpe_mm"].is_number());
    EXPECT_TRUE(row["id_switches"].is_number_integer());
  }
  EXPECT_NE(r.err.find("eval table1"), std::string::npos) << "progress goes to stderr";
}

TEST(CmdEvalTable1, OneRowWithATraceLinePerFusedFrame) {
  const auto path = std::filesystem::temp_directory_path() / "edgescene_table1_trace.csv";
  const auto r = edgescene::test::run_cli("eval table1 --frames 12 --persons 2 --seed 3 --row feedback --trace " +
                                          path.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 1u);
  EXPECT_EQ(j["rows"][0]["name"], "feedback");
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("row,frame,t,min_gt_distance_m,gt,pred,matched,mpjpe_mm", 0), 0u) << line;
  int lines = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(line.rfind("feedback,", 0), 0u) << line;
    ++lines;
  }
  EXPECT_EQ(lines, j["rows"][0]["fused_frames"].get<int>());
  std::filesystem::remove(path);
  EXPECT_NE(edgescene::test::run_cli("eval table1 --frames 2 --row nonsense").rc, 0);
}

TEST(CmdEvalTable1, BadOptionsFailClearly) {
  auto r = edgescene::test::run_cli("eval table1 --frames 0 --json");
  EXPECT_NE(r.rc, 0);
  r = edgescene::test::run_cli("eval table1 --frames 2 --scene /no/such/scene.yaml");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE((r.out + r.err).find("/no/such/scene.yaml"), std::string::npos);
}

}  // namespace
