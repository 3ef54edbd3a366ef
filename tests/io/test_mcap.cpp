// The MCAP writer and recorder checked by independent readers: @mcap/core (indexed and stream readers),
// @foxglove/rosmsg (the file's own ros2msg schemas) and @foxglove/rosmsg2-serialization (CDR), run by
// tests/io/read_mcap.mjs; then whole runs: `demo --mcap`, `export` of a recording vs `replay`, and a
// writer killed with SIGKILL.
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
#include <sstream>
#include <thread>

#include "core/semantic_classes.hpp"
#include "io/mcap_recorder.hpp"
#include "io/mcap_reference.hpp"
#include "test_data.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::read_mcap;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_io", name); }

Rig two_camera_rig() {
  Rig rig;
  Eigen::Matrix3d K;
  K << 600, 0, 320, 0, 610, 240, 0, 0, 1;
  for (int i = 0; i < 2; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1.5 * i, -2, 2.5);
    T.linear() = Eigen::AngleAxisd(0.3 + i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    rig.cameras.emplace_back("cam_" + std::to_string(i), CameraKind::kRgbd, Eigen::Vector2i(640, 480), K,
                             Distortion{0.1, -0.05, 0.001, 0.002, 0.01}, T);
  }
  return rig;
}

// Every type through the recorder with known values, decoded back by the reference readers.
TEST(McapRecorder, EveryChannelDecodesWithItsOwnSchemaToTheValuesWritten) {
  ES_REQUIRE_JS();
  const fs::path f = tmp("types.mcap");
  const Rig rig = two_camera_rig();
  {
    McapRecorder rec(f, rig);
    PoseView v;
    v.camera_id = "cam_1";
    v.stamp = 2'500'000'001;
    v.persons.resize(1);
    v.persons[0].track_id = 4;
    v.persons[0].keypoints[kLWrist].px = {101.5, 202.25};
    v.persons[0].keypoints[kLWrist].conf = 0.75;
    v.persons[0].keypoints[kLWrist].occluded = true;
    rec.add_pose_view(v);
    SemanticCloud c;
    c.sensor_id = "cam_0";
    c.stamp = 2'600'000'000;
    c.push_back_label({0.5f, -0.25f, 3.f}, semantic::kChair, 0.8f);
    c.push_back_label({1.f, 0.f, 2.f}, semantic::kTable, 0.6f);
    rec.add_cloud(c);
    pose3d::PoseFrameResult r;
    r.stamp = r.fused.stamp = 2'700'000'000;
    Person3D p;
    p.id = 9;
    for (int j = 0; j < kNumJoints; ++j) p.joints[j].pos = {0.1 * j, 1.0, 0.05 * j}, p.joints[j].conf = 1;
    r.fused.persons.push_back(p);
    Feedback fb;  // one view flags the left wrist occluded: displayed orange
    fb.camera_id = "cam_0";
    fb.persons.resize(1);
    fb.persons[0].track_id = 9;
    fb.persons[0].joints[kLWrist].score = 1;
    fb.persons[0].joints[kLWrist].occluded = true;
    r.feedback.push_back(fb);
    rec.add_result(r);
    map::MapUpdate u;
    u.stamp = 3'000'000'000;
    u.voxels.push_back({1, {1.f, 2.f, 0.5f}, semantic::kWall, 0.9f, false});
    u.voxels.push_back({2, {1.f, 2.f, 0.6f}, semantic::kWall, 0.7f, false});
    u.voxels.push_back({3, {3.f, 2.f, 0.1f}, semantic::kFloor, 0.95f, true});
    rec.add_map(u);
    rec.close();
  }
  const json j = read_mcap("indexed", f, "--full");
  ASSERT_FALSE(j.contains("failed")) << j.dump();
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_EQ(j["profile"], "ros2");
  EXPECT_GE(j["chunk_indexes"].get<int>(), 1);
  ASSERT_TRUE(j["statistics"].is_object());
  EXPECT_EQ(j["statistics"]["message_count"], j["messages"]);
  const json& ch = j["channels"];
  for (const char* t : {"/tf", "/cam_0/camera_info", "/cam_1/camera_info", "/cam_1/keypoints", "/cam_0/semantic_cloud",
                        "/skeletons", "/semantic_map"})
    EXPECT_TRUE(ch.contains(t)) << t;
  EXPECT_EQ(ch["/tf"]["schema"], "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(ch["/tf"]["first_log_time"], "2500000001") << "log time = the data's own stamp";

  const json& tf = ch["/tf"]["last"]["transforms"];
  ASSERT_EQ(tf.size(), 2u);
  EXPECT_EQ(tf[1]["child_frame_id"], "cam_1");
  EXPECT_EQ(tf[1]["header"]["frame_id"], "map");
  EXPECT_DOUBLE_EQ(tf[1]["transform"]["translation"]["x"].get<double>(), 1.5);
  const Eigen::Quaterniond q(rig.cameras[1].T_world_camera().rotation());
  EXPECT_NEAR(tf[1]["transform"]["rotation"]["z"].get<double>(), q.z(), 1e-12);
  EXPECT_NEAR(tf[1]["transform"]["rotation"]["w"].get<double>(), q.w(), 1e-12);
  EXPECT_EQ(tf[1]["header"]["stamp"]["sec"], 2);
  EXPECT_EQ(tf[1]["header"]["stamp"]["nanosec"], 500'000'001);

  const json& ci = ch["/cam_0/camera_info"]["last"];
  EXPECT_EQ(ci["width"], 640);
  EXPECT_EQ(ci["height"], 480);
  EXPECT_EQ(ci["distortion_model"], "plumb_bob");
  EXPECT_EQ(ci["d"], json({0.1, -0.05, 0.001, 0.002, 0.01}));
  EXPECT_EQ(ci["k"], json({600., 0., 320., 0., 610., 240., 0., 0., 1.}));
  EXPECT_EQ(ci["p"][3], 0.0);

  const json& kp = ch["/cam_1/keypoints"]["last"];
  EXPECT_EQ(kp["header"]["frame_id"], "cam_1");
  ASSERT_EQ(kp["persons"].size(), 1u);
  EXPECT_EQ(kp["persons"][0]["track_id"], 4);
  const json& wrist = kp["persons"][0]["keypoints"][kLWrist];
  EXPECT_EQ(wrist["x"], 101.5);
  EXPECT_EQ(wrist["y"], 202.25);
  EXPECT_EQ(wrist["confidence"], 0.75);
  EXPECT_EQ(wrist["occluded"], true);

  const json& sk = j["last_skeletons"];
  EXPECT_EQ(sk["ids"], json({9}));
  EXPECT_EQ(sk["frame"], "map");
  EXPECT_EQ(sk["first_action"], 3) << "each array replaces the previous (DELETEALL)";
  EXPECT_EQ(sk["orange_joints"], 1) << "the occluded wrist, in the viewer's orange";
  const json& markers = ch["/skeletons"]["last"]["markers"];
  ASSERT_EQ(markers.size(), 4u);
  EXPECT_EQ(markers[2]["points"][kLWrist]["x"].get<double>(), 0.1 * static_cast<int>(kLWrist));

  EXPECT_EQ(j["last_map"]["width"], 3);
  EXPECT_EQ(j["last_map"]["fields"], json({"x", "y", "z", "rgb", "label", "confidence"}));
  EXPECT_EQ(j["last_map"]["labels"],
            json({{std::to_string(semantic::kWall), 2}, {std::to_string(semantic::kFloor), 1}}));
  const json& cloud = ch["/cam_0/semantic_cloud"]["last_cloud"];
  EXPECT_EQ(cloud["frame"], "cam_0") << "sensor clouds stay in the camera frame; /tf places them";
  EXPECT_EQ(cloud["labels"], json({{std::to_string(semantic::kTable), 1}, {std::to_string(semantic::kChair), 1}}));
  fs::remove(f);
}

// A file cut anywhere (a writer killed mid-chunk): the stream reader gets every message of the complete
// chunks before the cut; the indexed reader refuses it (no summary) rather than read garbage.
TEST(McapWriter, ATruncatedFileReadsUpToItsLastCompleteChunk) {
  ES_REQUIRE_JS();
  const fs::path f = tmp("cut.mcap"), cut = tmp("cut_part.mcap");
  McapWriterOptions o;
  o.chunk_bytes = 4096;
  std::vector<std::uint64_t> sizes_after_chunk;  // file size and messages after each chunk
  std::vector<std::uint64_t> messages_after_chunk;
  {
    McapWriter w(f, o);
    const std::uint8_t schema[] = "uint8[] data\n";
    const auto ch =
        w.add_channel(w.add_schema("test_msgs/msg/Blob", "ros2msg", {schema, sizeof schema - 1}), "/blob", "cdr");
    std::vector<std::uint8_t> msg{0, 1, 0, 0, 100, 0, 0, 0};
    msg.resize(8 + 100, 7);
    for (int i = 0; i < 400; ++i) {
      const std::uint32_t before = w.chunks();
      w.write(ch, 1000 + i, 1000 + i, msg);
      if (w.chunks() > before) sizes_after_chunk.push_back(w.bytes_written()), messages_after_chunk.push_back(i + 1);
    }
    ASSERT_GE(sizes_after_chunk.size(), 5u);
    // The file as a kill -9 would leave it: the bytes up to somewhere inside the 4th chunk's successor.
    std::ifstream in(f, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    ASSERT_GE(bytes.size(), sizes_after_chunk[3] + 100);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, sizes_after_chunk[3] + 100);
    w.close();
  }
  const json s = read_mcap("stream", cut);
  ASSERT_FALSE(s.contains("failed")) << s.dump();
  EXPECT_TRUE(s["errors"].empty());
  EXPECT_EQ(s["messages"], messages_after_chunk[3]);
  EXPECT_FALSE(s["done"].get<bool>());
  EXPECT_TRUE(read_mcap("indexed", cut).contains("failed"));
  const json full = read_mcap("indexed", f);
  ASSERT_FALSE(full.contains("failed")) << full.dump();
  EXPECT_EQ(full["messages"], 400);
  EXPECT_EQ(full["chunk_indexes"], full["statistics"]["chunk_count"]);
  fs::remove(f);
  fs::remove(cut);
}

}  // namespace
}  // namespace edgescene::io
