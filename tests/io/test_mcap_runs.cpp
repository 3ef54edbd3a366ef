// Whole runs recorded as MCAP, read back by the reference readers (tests/io/read_mcap.mjs): a
// `demo --mcap` run's content against what the demo reports, `export` of a recording against `replay`,
// and a recording process killed with SIGKILL.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "cli_process.hpp"
#include "io/mcap_reference.hpp"
#include "test_data.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::read_mcap;
using test::spawn;
using test::wait_for;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_io_runs", name); }
// Below Linux's ephemeral port range, apart from test_net's.
int port() { return 24400 + getpid() % 300 * 2; }

TEST(McapRuns, DemoRecordingHoldsThePersonsTheMapAndEveryCamera) {
  ES_REQUIRE_JS();
  const fs::path f = tmp("demo.mcap");
  const auto r = test::run_cli("demo --duration 5 --cameras 8 --persons 4 --viewer-port -1 --port " +
                               std::to_string(port()) + " --mcap " + f.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json demo = json::parse(r.out);
  const json& rec = demo["backend"]["mcap"];
  ASSERT_TRUE(rec.is_object()) << demo.dump();
  EXPECT_EQ(rec["dropped"], 0);
  EXPECT_EQ(rec["undecodable"], 0);
  const json j = read_mcap("indexed", f);
  ASSERT_FALSE(j.contains("failed")) << j.dump();
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_GE(j["chunk_indexes"].get<int>(), 2) << "a 5 s run spans several chunks (one per second at most)";
  EXPECT_EQ(j["statistics"]["message_count"], j["messages"]);
  // Every channel: one per kind, per camera where per camera, each message decoded.
  for (const auto& [topic, n] : rec["messages"].items()) EXPECT_EQ(j["channels"][topic]["count"], n) << topic;
  EXPECT_EQ(j["channels"]["/skeletons"]["count"], demo["backend"]["fused_frames"]);
  // The last frame set's tracks, the last map output's voxels and labels, every camera's pose.
  const json& sk = j["last_skeletons"];
  EXPECT_EQ(sk["log_time"], std::to_string(rec["last_skeletons"]["stamp"].get<std::int64_t>()));
  EXPECT_EQ(std::multiset<int>(sk["ids"].begin(), sk["ids"].end()),
            std::multiset<int>(rec["last_skeletons"]["ids"].begin(), rec["last_skeletons"]["ids"].end()));
  EXPECT_GE(sk["ids"].size(), 1u);
  EXPECT_LE(sk["ids"].size(), 4u) << "at most the demo's persons";
  EXPECT_EQ(j["last_map"]["log_time"], std::to_string(rec["last_map"]["stamp"].get<std::int64_t>()));
  EXPECT_EQ(j["last_map"]["width"], rec["last_map"]["voxels"]);
  EXPECT_GT(j["last_map"]["width"].get<long>(), 100);
  EXPECT_EQ(j["last_map"]["labels"], rec["last_map"]["labels"]);
  for (int i = 0; i < 8; ++i)
    EXPECT_TRUE(j["channels"].contains("/" + j["tf_children"][i].get<std::string>() + "/camera_info"));
  EXPECT_EQ(j["tf_children"].size(), 8u);
  fs::remove(f);
}

TEST(McapRuns, ExportOfARecordingHasTheReplaysSkeletons) {
  ES_REQUIRE_JS();
  const fs::path rec = tmp("run.esrec"), replay = tmp("replay.jsonl"), f = tmp("export.mcap"), be = tmp("be.json"),
                 se = tmp("se.json");
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(port());
  const pid_t backend = spawn({"backend", "--rig", "sim:4", "--listen", ep, "--viewer-port", "-1", "--duration", "4",
                               "--record", rec.string(), "--json"},
                              be);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const pid_t sensors =
      spawn({"sensor", "--input", "sim", "--rig", "sim:4", "--backend", ep, "--duration", "3", "--json"}, se);
  EXPECT_EQ(wait_for(sensors, 30), 0);
  ASSERT_EQ(wait_for(backend, 30), 0);
  const auto r = test::run_cli("replay " + rec.string() + " --rig sim:4 --out " + replay.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto e = test::run_cli("export --from " + rec.string() + " --rig sim:4 --mcap " + f.string() + " --json");
  ASSERT_EQ(e.rc, 0) << e.err;
  const json j = read_mcap("indexed", f, "--skeletons");
  ASSERT_FALSE(j.contains("failed")) << j.dump().substr(0, 2000);
  EXPECT_TRUE(j["errors"].empty());
  std::ifstream in(replay);
  std::vector<json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  const json& sk = j["skeletons"];
  ASSERT_EQ(sk.size(), lines.size());
  ASSERT_GE(lines.size(), 3u) << "too few frame sets to compare";
  long joints = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(sk[i]["log_time"], std::to_string(lines[i]["stamp"].get<std::int64_t>())) << i;
    SCOPED_TRACE(i);
    test::expect_skeleton_joints_equal(sk[i]["joints"], lines[i]["persons"], &joints);
  }
  EXPECT_GT(joints, 0);
  for (const auto& p : {rec, replay, f, be, se}) fs::remove(p);
}

TEST(McapRuns, AKilledRecorderLeavesEveryCompleteChunkReadable) {
  ES_REQUIRE_JS();
  const fs::path f = tmp("killed.mcap"), out = tmp("killed.json");
  const pid_t demo = spawn({"demo", "--cameras", "6", "--persons", "3", "--viewer-port", "-1", "--port",
                            std::to_string(port() + 1000), "--mcap", f.string()},
                           out);
  // Until the file grew three times (the writer flushes only after a chunk: three chunks on disk), or 90 s.
  std::uintmax_t size = 0;
  int growths = 0;
  for (int i = 0; i < 900 && growths < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::error_code ec;
    const std::uintmax_t now = fs::file_size(f, ec);
    if (!ec && now > size) ++growths, size = now;
  }
  kill(demo, SIGKILL);
  waitpid(demo, nullptr, 0);
  ASSERT_GT(size, 0u) << "nothing recorded";
  const json s = read_mcap("stream", f);
  ASSERT_FALSE(s.contains("failed")) << s.dump();
  EXPECT_TRUE(s["errors"].empty()) << s["errors"].dump();
  EXPECT_FALSE(s["done"].get<bool>()) << "no footer after a kill";
  EXPECT_GT(s["messages"].get<long>(), 0);
  EXPECT_TRUE(s["channels"].contains("/skeletons"));
  EXPECT_TRUE(s["channels"].contains("/tf"));
  EXPECT_TRUE(read_mcap("indexed", f).contains("failed")) << "no summary: the indexed reader must refuse it";
  fs::remove(f);
  fs::remove(out);
}

}  // namespace
}  // namespace edgescene::io
