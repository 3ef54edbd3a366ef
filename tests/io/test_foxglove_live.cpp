// The live Foxglove WebSocket server: fed by the same encoder as the MCAP file (io/ros2_sink.hpp), and
// read by the reference client (tests/io/foxglove_client.mjs: @foxglove/ws-protocol over `ws`, decoded with
// @foxglove/rosmsg2-serialization using the schemas the server advertised).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "core/semantic_classes.hpp"
#include "io/mcap_recorder.hpp"
#include "io/mcap_reference.hpp"
#include "test_data.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The reference client as well as the MCAP readers: a skip (a failure under CI=true) without them.
#define ES_REQUIRE_FOXGLOVE_JS()                                                                                  \
  ES_REQUIRE_JS();                                                                                                \
  if (!fs::exists(test::source_dir() / "third_party/npm-test/node_modules/@foxglove/ws-protocol/package.json")) { \
    if (test::in_ci()) FAIL() << "run scripts/fetch_test_js";                                                     \
    GTEST_SKIP() << "@foxglove/ws-protocol is missing (scripts/fetch_test_js)";                                   \
  }

struct Captured : Ros2Sink {
  std::vector<std::tuple<std::string, std::string, std::uint64_t, Bytes>> messages;
  void write(const std::string& topic, const RosSchema& schema, std::uint64_t t, const Bytes& cdr) override {
    messages.emplace_back(topic, schema.name, t, cdr);
  }
};

Rig one_camera_rig() {
  Rig rig;
  Eigen::Matrix3d K;
  K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  rig.cameras.emplace_back("cam_0", CameraKind::kRgbd, Eigen::Vector2i(640, 480), K, Distortion{},
                           Eigen::Isometry3d::Identity());
  return rig;
}

void feed(McapRecorder& rec) {
  SemanticCloud c;
  c.sensor_id = "cam_0";
  c.stamp = 1'000'000'000;
  c.push_back_label({0.5f, -0.25f, 3.f}, semantic::kChair, 0.8f);
  rec.add_cloud(c);
  pose3d::PoseFrameResult r;
  r.stamp = r.fused.stamp = 1'100'000'000;
  Person3D p;
  p.id = 3;
  for (int j = 0; j < kNumJoints; ++j) p.joints[j].pos = {0.1 * j, 1.0, 0.05 * j}, p.joints[j].conf = 1;
  r.fused.persons.push_back(p);
  rec.add_result(r);
  map::MapUpdate u;
  u.stamp = 2'500'000'000;  // past tf_period_s: /tf and camera_info again
  u.voxels.push_back({1, {1.f, 2.f, 0.5f}, semantic::kWall, 0.9f, false});
  rec.add_map(u);
}

// The sink sees exactly what the file gets, and a recorder without a file encodes the same bytes.
TEST(Ros2Sink, GetsEveryRecordedMessageAndNeedsNoFile) {
  const fs::path f = test::binary_dir() / ("test_io_sink_" + std::to_string(getpid()) + ".mcap");
  Captured with_file, without_file;
  McapRecorder a(f, one_camera_rig()), b("", one_camera_rig());
  a.add_sink(&with_file);
  b.add_sink(&without_file);
  feed(a);
  feed(b);
  a.close();
  b.close();
  EXPECT_TRUE(fs::file_size(f) > 0);
  EXPECT_EQ(b.bytes_written(), 0u);
  std::map<std::string, long> counts;
  for (const auto& m : with_file.messages) ++counts[std::get<0>(m)];
  EXPECT_EQ(counts, a.summary().messages);
  EXPECT_EQ(counts["/tf"], 2) << "at the first stamp and again after tf_period_s";
  ASSERT_EQ(with_file.messages.size(), without_file.messages.size());
  EXPECT_EQ(with_file.messages, without_file.messages);
  EXPECT_EQ(std::get<1>(with_file.messages.back()), "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(std::get<2>(with_file.messages.back()), 2'500'000'000u) << "log time = the data's own stamp";
  fs::remove(f);
}

json run_client(const std::string& topics, const std::string& demo_args) {
  const std::string cmd = "node " + (test::source_dir() / "tests/io/foxglove_client.mjs").string() + " " +
                          test::cli_binary().string() + " " + topics + " " + demo_args + " 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 65536> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int rc = pclose(p);
  json j = json::parse(out, nullptr, false);
  if (rc != 0 || !j.is_object()) return json{{"failed", out}};
  return j;
}

// Below Linux's ephemeral port range, apart from the other process tests' (test_mcap_runs: 24400 + 2k).
int port() { return 25100 + getpid() % 300 * 2; }

TEST(FoxgloveLive, DemoDeliversDecodableSkeletonsAndMapToTheReferenceClient) {
  ES_REQUIRE_FOXGLOVE_JS();
  const json j = run_client("/skeletons,/semantic_map",
                            "--cameras 8 --persons 4 --duration 8 --foxglove-port 0 "
                            "--viewer-port -1 --port " +
                                std::to_string(port()) + " --json");
  ASSERT_FALSE(j.contains("failed")) << j.dump();
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_EQ(j["demo_rc"], 0);
  EXPECT_EQ(j["url"].get<std::string>().rfind("ws://127.0.0.1:", 0), 0u) << "loopback unless --bind says otherwise";
  const json& info = j["server_info"];
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["supportedEncodings"], json::array({"cdr"}));
  EXPECT_TRUE(info["capabilities"].empty());
  // The MCAP recorder's channels and schemas: every camera's camera_info among them.
  const json& adv = j["advertised"];
  for (const auto& [topic, schema] :
       std::vector<std::pair<std::string, std::string>>{{"/tf", "tf2_msgs/msg/TFMessage"},
                                                        {"/skeletons", "visualization_msgs/msg/MarkerArray"},
                                                        {"/semantic_map", "sensor_msgs/msg/PointCloud2"},
                                                        {"/cam_07/camera_info", "sensor_msgs/msg/CameraInfo"}}) {
    ASSERT_TRUE(adv.contains(topic)) << topic << ": " << adv.dump();
    EXPECT_EQ(adv[topic]["schemaName"], schema);
    EXPECT_EQ(adv[topic]["encoding"], "cdr");
    EXPECT_EQ(adv[topic]["schemaEncoding"], "ros2msg");
  }
  int cameras = 0;
  for (const auto& [topic, c] : adv.items())
    cameras += topic.size() > 12 && topic.substr(topic.size() - 12) == "/camera_info";
  EXPECT_EQ(cameras, 8);
  // Skeletons: per track a LINE_LIST (5) of bones, a SPHERE_LIST (7) of joints and a TEXT (9) id.
  const json& sk = j["topics"]["/skeletons"];
  ASSERT_GE(sk["decoded"].size(), 1u) << j.dump().substr(0, 3000);
  std::string last_time = "0";
  for (const json& m : sk["decoded"]) {
    EXPECT_EQ(m["frame_id"], "map");
    const std::size_t ids = m["ids"].size();
    EXPECT_GE(ids, 1u);
    EXPECT_LE(ids, 4u) << "at most the demo's persons";
    EXPECT_EQ(m["types"]["5"], ids);
    EXPECT_EQ(m["types"]["9"], ids);
    EXPECT_EQ(m["markers"], 1 + 3 * ids) << "DELETEALL first, then three per track";
    EXPECT_GE(m["log_time"].get<std::string>().size(), last_time.size());
    last_time = m["log_time"];
  }
  // The map: the six fields, points, and the bytes of width points.
  const json& map = j["topics"]["/semantic_map"];
  ASSERT_GE(map["decoded"].size(), 1u) << j.dump().substr(0, 3000);
  for (const json& m : map["decoded"]) {
    EXPECT_EQ(m["fields"], json::array({"x", "y", "z", "rgb", "label", "confidence"}));
    EXPECT_GT(m["width"].get<long>(), 0);
    EXPECT_EQ(m["height"], 1);
    EXPECT_EQ(m["data_bytes"].get<long>(), m["width"].get<long>() * m["point_step"].get<long>());
    EXPECT_EQ(m["frame_id"], "map");
  }
  // What the server says it did: every message the client got was sent, no bad request.
  const json& fox = j["demo"]["backend"]["foxglove"];
  ASSERT_TRUE(fox.is_object()) << j["demo"].dump().substr(0, 2000);
  EXPECT_GE(fox["sent"].get<long>(), sk["received"].get<long>() + map["received"].get<long>());
  EXPECT_EQ(fox["bad_requests"], 0);
  EXPECT_EQ(fox["port"].get<int>(), std::stoi(j["url"].get<std::string>().substr(15)));
}

// The protocol's edges: the subprotocol is required, a subscribe to an unknown channel gets an error
// status (and is counted), an unsubscribe ends the old subscription's messages.
TEST(FoxgloveLive, RefusesABareUpgradeAnswersABadSubscribeAndUnsubscribes) {
  ES_REQUIRE_FOXGLOVE_JS();
  const json j =
      run_client("probe", "--cameras 4 --persons 2 --duration 60 --foxglove-port 0 --viewer-port -1 --port " +
                              std::to_string(port() + 1) + " --json");
  ASSERT_FALSE(j.contains("failed")) << j.dump();
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_EQ(j["bare"], 400) << "an upgrade without foxglove.websocket.v1";
  const json& p = j["probe"];
  ASSERT_GE(p["old_received"].get<long>(), 5) << j.dump().substr(0, 2000);
  EXPECT_GT(p["new_received"].get<long>(), 0) << "the run ended before the new subscription got a message";
  EXPECT_EQ(p["old_after_new"], 0);
  ASSERT_EQ(p["statuses"].size(), 1u);
  EXPECT_EQ(p["statuses"][0]["level"], 2);
  EXPECT_EQ(j["demo"]["backend"]["foxglove"]["bad_requests"], 1);
}

// A client that subscribes late (after 5 skeletons: the demo's first /tf went out before them) gets /tf
// and every camera_info at once: before the first message of a /skeletons subscription it makes right
// after them. Without latching /tf would wait for the next second of data, while that subscription gets
// skeletons at up to 30 Hz.
TEST(FoxgloveLive, ALateSubscriberGetsTheRigAndTheMapAtOnce) {
  ES_REQUIRE_FOXGLOVE_JS();
  const json j = run_client("late", "--cameras 8 --persons 4 --duration 60 --foxglove-port 0 --viewer-port -1 --port " +
                                        std::to_string(port() + 3) + " --json");
  ASSERT_FALSE(j.contains("failed")) << j.dump();
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_EQ(j["demo_rc"], 0);
  const json& l = j["late"];
  ASSERT_TRUE(l.is_object()) << j.dump().substr(0, 2000);
  ASSERT_GE(l["early_received"].get<long>(), 5) << "the run ended before the client subscribed late: " << l.dump();
  std::set<std::string> subscribed;
  for (const json& t : l["subscribed"]) subscribed.insert(t.get<std::string>());
  ASSERT_TRUE(subscribed.count("/tf")) << l.dump();
  int cameras = 0;
  for (const auto& topic : subscribed) {
    ASSERT_TRUE(l["before_new_skeletons"].contains(topic)) << topic << " never arrived: " << l.dump();
    // The map's channel may have been advertised a moment before its first message was queued.
    if (topic != "/semantic_map") {
      EXPECT_EQ(l["before_new_skeletons"][topic], true) << topic << " came only after newer skeletons: " << l.dump();
    }
    if (topic.size() > 12 && topic.substr(topic.size() - 12) == "/camera_info") {
      ++cameras;
      EXPECT_EQ(l["first"][topic]["frame_id"], topic.substr(1, topic.size() - 13));
      EXPECT_GT(l["first"][topic]["width"].get<int>(), 0);
    }
  }
  EXPECT_EQ(cameras, 8);
  EXPECT_EQ(l["first"]["/tf"]["frames"].size(), 8u) << "every camera's pose";
  EXPECT_GT(l["skeletons_new"].get<long>(), 0)
      << "the run ended before the second /skeletons subscription got a message";
  const json& fox = j["demo"]["backend"]["foxglove"];
  EXPECT_GE(fox["sent_latched"].get<long>(), static_cast<long>(subscribed.size())) << fox.dump();
  EXPECT_EQ(fox["bad_requests"], 0);
  RecordProperty("late", l.dump());
}

TEST(FoxgloveLive, ANonLoopbackBindWithoutATokenIsRefused) {
  const auto r = test::run_cli(
      "demo --duration 1 --cameras 2 --persons 1 --viewer-port -1 --foxglove-port 0 --bind 0.0.0.0 --port " +
      std::to_string(port() + 2));
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("not loopback"), std::string::npos) << r.err;
  const auto bad = test::run_cli("demo --duration 1 --viewer-port -1 --foxglove-port 70000");
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.err.find("--foxglove-port"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace edgescene::io
