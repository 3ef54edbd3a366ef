// Whole processes over loopback: a sensor process killed and restarted rejoins while the backend keeps
// running; a recorded run replays to exactly the same fused results; recordings with a torn tail.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "backend/map/snapshot.hpp"
#include "net/recorder.hpp"
#include "sensor/model_files.hpp"
#include "cli_process.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::read_json;
using test::spawn;
using test::wait_for;
using test::wait_for_file;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_net", name); }
// Below Linux's ephemeral port range (32768–60999), like test_transport.cpp's ports.
std::string endpoint() { return "tcp://127.0.0.1:" + std::to_string(23200 + getpid() % 300 * 2); }

TEST(Processes, KilledSensorRestartsAndRejoinsWhileTheBackendRuns) {
  const fs::path be_out = tmp("backend.json"), s1 = tmp("s1.json"), s2 = tmp("s2.json"), other = tmp("other.json"),
                 ready1 = tmp("ready1"), ready2 = tmp("ready2");
  // Event-driven, not timed: each life of the victim is killed / awaited only after it has published
  // (readiness files), and backend and steady sensor run until told to stop, however loaded the machine.
  const pid_t backend =
      spawn({"backend", "--rig", "sim:4", "--listen", endpoint(), "--viewer-port", "-1", "--json"}, be_out);
  // cam_01 runs throughout; cam_00 is killed (SIGKILL: no goodbye) and started again.
  const pid_t steady =
      spawn({"sensor", "--input", "sim", "--rig", "sim:4", "--id", "cam_01", "--backend", endpoint(), "--json"}, other);
  pid_t victim = spawn({"sensor", "--input", "sim", "--rig", "sim:4", "--id", "cam_00", "--backend", endpoint(),
                        "--ready-file", ready1.string(), "--json"},
                       s1);
  ASSERT_TRUE(wait_for_file(ready1, 60)) << "the first life never published";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(victim, SIGKILL);
  waitpid(victim, nullptr, 0);
  victim = spawn({"sensor", "--input", "sim", "--rig", "sim:4", "--id", "cam_00", "--backend", endpoint(), "--duration",
                  "2", "--ready-file", ready2.string(), "--json"},
                 s2);
  EXPECT_TRUE(wait_for_file(ready2, 60)) << "the second life never published";
  EXPECT_EQ(wait_for(victim, 60), 0);
  kill(steady, SIGTERM);
  EXPECT_EQ(wait_for(steady, 20), 0);
  kill(backend, SIGTERM);
  ASSERT_EQ(wait_for(backend, 25), 0) << "the backend must keep running and exit cleanly";
  const json b = read_json(be_out), r = read_json(s2);
  ASSERT_TRUE(b.is_object());
  ASSERT_TRUE(r.is_object());
  EXPECT_GE(b["restarts"].get<long>(), 1) << b.dump();  // cam_00's sequence started again
  EXPECT_EQ(b["bad"].get<long>(), 0);
  // The restarted sensor was heard and answered: the backend counted poses of both lives of cam_00
  // (more than the second life sent), and the new process got feedback.
  EXPECT_GT(r["sensors"][0]["poses_sent"].get<long>(), 0) << r.dump();
  EXPECT_GT(b["sensors"]["cam_00"]["poses"].get<long>(), r["sensors"][0]["poses_sent"].get<long>());
  EXPECT_GT(r["sensors"][0]["feedback"].get<long>(), 0) << r.dump();
  EXPECT_GT(b["fused_frames"].get<long>(), 0);
  for (const auto& f : {be_out, s1, s2, other, ready1, ready2}) fs::remove(f);
}

TEST(Processes, RealInputSensorWithItsRigCameraFeedsTheBackend) {
  // `sensor --rig R --id ID --input RGBD_DIR --backend …`: the CNN path on real frames, the rig's
  // calibration, poses and semantic clouds to a backend running the same rig.
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  ES_REQUIRE_DATA(rgbd, "rgbd/kinect-slambook");
  const fs::path rig = tmp("rig.yaml"), be_out = tmp("real_backend.json"), se_out = tmp("real_sensor.json");
  std::ofstream(rig)
      << "cameras:\n"
         "  - {id: kinect, kind: rgbd, image_size: [640, 480], K: [518, 0, 325.5, 0, 519, 253.5, 0, 0, 1],\n"
         "     T_world_camera: [0, 0, 1, 0, -1, 0, 0, 0, 0, -1, 0, 1.4, 0, 0, 0, 1]}\n"
         "  - {id: other, kind: rgb, image_size: [640, 480], K: [518, 0, 325.5, 0, 519, 253.5, 0, 0, 1],\n"
         "     T_world_camera: [0, 0, -1, 6, 1, 0, 0, 0, 0, -1, 0, 1.4, 0, 0, 0, 1]}\n";
  const pid_t backend =
      spawn({"backend", "--rig", rig.string(), "--listen", endpoint(), "--viewer-port", "-1", "--json"}, be_out);
  std::this_thread::sleep_for(
      std::chrono::seconds(2));  // bound before the sensor publishes (PUB drops before the subscription)
  const pid_t sensor = spawn({"sensor", "--rig", rig.string(), "--id", "kinect", "--input", rgbd.string(),
                              "--cloud-period", "0", "--backend", endpoint(), "--json"},
                             se_out);
  EXPECT_EQ(wait_for(sensor, 120), 0);
  kill(backend, SIGTERM);
  ASSERT_EQ(wait_for(backend, 25), 0);
  const json b = read_json(be_out), r = read_json(se_out);
  ASSERT_TRUE(b.is_object());
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["extrinsics"].get<std::string>(), "rig " + rig.string());
  EXPECT_EQ(r["network"]["poses_sent"].get<long>(), 5) << r["network"].dump();
  EXPECT_EQ(r["network"]["clouds_sent"].get<long>(), 5);
  EXPECT_EQ(r["network"]["dropped"].get<long>(), 0);
  EXPECT_EQ(b["sensors"]["kinect"]["poses"].get<long>(), 5) << b.dump();
  EXPECT_EQ(b["sensors"]["kinect"]["clouds"].get<long>(), 5);
  EXPECT_EQ(b["bad"].get<long>(), 0);
  EXPECT_EQ(b["rejected_clouds"].get<long>(), 0);
  EXPECT_GT(b["clouds_integrated"].get<long>(), 0);
  EXPECT_GT(b["map_voxels"].get<long>(), 1000);
  for (const auto& f : {rig, be_out, se_out}) fs::remove(f);
}

TEST(Processes, BackendWritesMapSnapshotsWhileRunning) {
  const fs::path dir = tmp("snapshots"), be_out = tmp("snap_backend.json"), se_out = tmp("snap_sensor.json");
  fs::remove_all(dir);
  const pid_t backend = spawn({"backend", "--rig", "sim:4", "--listen", endpoint(), "--viewer-port", "-1", "--snapshot",
                               dir.string(), "--snapshot-period", "0.5", "--json"},
                              be_out);
  const pid_t sensors =
      spawn({"sensor", "--input", "sim", "--rig", "sim:4", "--backend", endpoint(), "--json"}, se_out);
  // A snapshot with mapped voxels appears while both still run (the RGB-D sensors' clouds at 1 Hz).
  std::size_t voxels = 0;
  for (int i = 0; i < 600 && voxels == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!fs::exists(dir / "map.esmap")) continue;
    map::VoxelMap m;
    ASSERT_NO_THROW(map::load_snapshot(dir / "map.esmap", &m));  // never torn: written to .tmp, renamed
    voxels = m.size();
  }
  EXPECT_GT(voxels, 0u) << "no snapshot with voxels while running";
  EXPECT_EQ(waitpid(backend, nullptr, WNOHANG), 0) << "the backend must still be running";
  kill(sensors, SIGTERM);
  EXPECT_EQ(wait_for(sensors, 20), 0);
  kill(backend, SIGTERM);
  ASSERT_EQ(wait_for(backend, 25), 0);
  const json b = read_json(be_out);
  ASSERT_TRUE(b.is_object());
  EXPECT_GE(b["snapshots"].get<long>(), 1) << b.dump();
  EXPECT_EQ(b["snapshot_errors"].get<long>(), 0);
  map::VoxelMap final_map;
  map::load_snapshot(dir / "map.esmap", &final_map);  // the one at exit
  EXPECT_EQ(final_map.size(), b["map_voxels"].get<std::size_t>());
  EXPECT_NE(test::run_cli("backend --rig sim:4 --snapshot-period 1 --duration 0.1").rc,
            0);  // a period needs --snapshot
  fs::remove_all(dir);
  for (const auto& f : {be_out, se_out}) fs::remove(f);
}

TEST(Processes, ReplayReproducesTheLiveResultsExactly) {
  const fs::path rec = tmp("run.esrec"), live = tmp("live.jsonl"), replay = tmp("replay.jsonl"), be = tmp("be.json"),
                 se = tmp("se.json");
  const pid_t backend = spawn({"backend", "--rig", "sim:6", "--listen", endpoint(), "--viewer-port", "-1", "--duration",
                               "5", "--record", rec.string(), "--out", live.string(), "--json"},
                              be);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const pid_t sensors =
      spawn({"sensor", "--input", "sim", "--rig", "sim:6", "--backend", endpoint(), "--duration", "3", "--json"}, se);
  EXPECT_EQ(wait_for(sensors, 20), 0);
  ASSERT_EQ(wait_for(backend, 20), 0);
  const auto r = test::run_cli("replay " + rec.string() + " --rig sim:6 --out " + replay.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_GT(j["records"].get<long>(), 100);
  EXPECT_FALSE(j["torn_tail"].get<bool>());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string a = slurp(live), b = slurp(replay);
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 10) << "the live run fused too few frame sets";
  EXPECT_EQ(a, b) << "replay differs from the live run";
  // Republished at full speed to a second running backend, as if the sensors were there, with the
  // deferred occlusion flags: the same as the local replay with them.
  const fs::path remote = tmp("remote.jsonl"), be2 = tmp("be2.json"), replay_deferred = tmp("replay_deferred.jsonl");
  const auto rd =
      test::run_cli("replay " + rec.string() + " --rig sim:6 --deferred-occlusion --out " + replay_deferred.string());
  ASSERT_EQ(rd.rc, 0) << rd.err;
  const std::string ep2 = "tcp://127.0.0.1:" + std::to_string(24100 + getpid() % 300 * 2);
  const pid_t backend2 = spawn({"backend", "--rig", "sim:6", "--listen", ep2, "--viewer-port", "-1",
                                "--deferred-occlusion", "--stale-at-start", "0", "--out", remote.string(), "--json"},
                               be2);
  const auto rp = test::run_cli("replay " + rec.string() + " --to " + ep2 + " --connect-wait 1.5 --json");
  ASSERT_EQ(rp.rc, 0) << rp.err;
  const json jp = json::parse(rp.out);
  EXPECT_EQ(jp["sent"].get<long>(), j["records"].get<long>());
  EXPECT_EQ(jp["dropped"].get<long>(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last messages in flight
  kill(backend2, SIGTERM);
  ASSERT_EQ(wait_for(backend2, 25), 0);
  const json b2 = read_json(be2);
  EXPECT_EQ(b2["received"].get<long>(), j["records"].get<long>()) << b2.dump();
  EXPECT_EQ(slurp(remote), slurp(replay_deferred)) << "the republished run differs from the replay";
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 10);
  for (const auto& f : {rec, live, replay, be, se, remote, be2, replay_deferred}) fs::remove(f);
}

TEST(Processes, BenchLatencyReportsTheDesignKeys) {
  const auto r = test::run_cli("bench latency --sensors 4 --duration 1 --warmup 1 --no-clouds --port " +
                               std::to_string(23900 + getpid() % 40 * 2) + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* k : {"sensors", "p50_ms", "p99_ms", "bandwidth_kBps", "raw_rgbd_kBps", "dropped"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["sensors"], 4);
  EXPECT_TRUE(j["bandwidth_kBps"].contains("rgbd") && j["bandwidth_kBps"].contains("rgb"));
  EXPECT_NEAR(j["raw_rgbd_kBps"].get<double>(), 61056, 1e-6);
  ASSERT_TRUE(j["p50_ms"].is_number()) << "no feedback came back";
  EXPECT_LE(j["p50_ms"].get<double>(), j["p99_ms"].get<double>());
  EXPECT_GT(j["feedback_received"].get<long>(), 0);
  EXPECT_EQ(j["dropped"].get<long>(), 0);
}

// bench latency --record: the file holds every message the backend took, and replaying it fuses the same
// frame sets (what makes the backend's per-message work comparable between two builds without a clock).
TEST(Processes, BenchLatencyRecordReplaysTheSameFrameSets) {
  const fs::path rec = tmp("bench_latency.esrec");
  const auto r = test::run_cli("bench latency --sensors 4 --duration 1 --warmup 1 --port " +
                               std::to_string(23980 + getpid() % 40 * 2) + " --record " + rec.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_GT(j["fused_frames"].get<long>(), 0);
  const auto rp = test::run_cli("replay " + rec.string() + " --rig sim:4 --json");
  ASSERT_EQ(rp.rc, 0) << rp.err;
  const json jr = json::parse(rp.out);
  EXPECT_EQ(jr["records"].get<long>(), j["backend"]["received"].get<long>() + j["backend"]["bad"].get<long>());
  EXPECT_EQ(jr["fused_frames"].get<long>(), j["fused_frames"].get<long>());
  EXPECT_EQ(jr["damaged_records"].get<long>(), 0);
  fs::remove(rec);
}

TEST(Recorder, RoundTripAndTornTail) {
  const fs::path f = tmp("torn.esrec");
  {
    Recorder r(f);
    r.write(5, Received{"poses/cam_00", {1, 2, 3}, {}});
    r.write(9, Received{"cloud/cam_00", std::vector<std::uint8_t>(1000, 7), {}});
  }
  {
    RecordReader rd(f);
    auto a = rd.next();
    ASSERT_TRUE(a);
    EXPECT_EQ(a->t, 5);
    EXPECT_EQ(a->message.topic, "poses/cam_00");
    EXPECT_EQ(a->message.payload, (std::vector<std::uint8_t>{1, 2, 3}));
    auto b = rd.next();
    ASSERT_TRUE(b);
    EXPECT_EQ(b->message.payload.size(), 1000u);
    EXPECT_FALSE(rd.next());
    EXPECT_FALSE(rd.torn());
  }
  fs::resize_file(f, fs::file_size(f) - 10);  // a recorder killed mid-write
  RecordReader rd(f);
  EXPECT_TRUE(rd.next());
  EXPECT_FALSE(rd.next());
  EXPECT_TRUE(rd.torn());
  std::ofstream(tmp("junk.esrec")) << "not a recording";
  EXPECT_THROW(RecordReader(tmp("junk.esrec")), std::runtime_error);
  fs::remove(f);
  fs::remove(tmp("junk.esrec"));
}

}  // namespace
}  // namespace edgescene::net
