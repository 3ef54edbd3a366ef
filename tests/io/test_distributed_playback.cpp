// The distributed path on recordings: four `sensor --input VIDEO --backend …` processes (one per
// camera of pose2sim-video, all given the same --start-at) and one `backend` on loopback. Each sensor
// plays its video in real time and stamps frame i with start + t_i / speed, so the backend's sync pairs
// the same instant of every camera; both participants must then be tracked through the fused sets, and
// the fused skeletons must be `mocap`'s on the same frames (one process, same networks, same backend).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/system_clock.hpp"
#include "io/frame_source.hpp"
#include "io/poses3d_compare.hpp"
#include "sensor/model_files.hpp"
#include "cli_process.hpp"
#include "test_data.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::read_json;

/// `edgescene args…` with stdout to `out`, stderr to `err`; killed (SIGKILL) and reaped when the
/// object goes unless it was waited for, so a failing test leaves no process behind.
class CliProcess {
 public:
  CliProcess(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
    std::fflush(nullptr);  // else the child's freopen writes the parent's buffered output a second time
    pid_ = fork();
    if (pid_ == 0) {
      const std::string bin = test::cli_binary().string();
      std::vector<char*> argv{const_cast<char*>(bin.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
  }
  ~CliProcess() {
    if (pid_ > 0) kill(pid_, SIGKILL), waitpid(pid_, nullptr, 0);
  }
  /// Exit code within timeout_s, else −1 (killed).
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (pid_ > 0 && std::chrono::steady_clock::now() < end) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }
  void terminate() {
    if (pid_ > 0) kill(pid_, SIGTERM);
  }

 private:
  pid_t pid_ = -1;
};

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_io", name); }

/// `mocap` on the first `frames` frame sets of the same videos and calibration; its poses3d.jsonl.
fs::path run_mocap(const fs::path& rig, const fs::path& videos, const std::string& frames,
                   const std::string& pose_model) {
  const fs::path dir = tmp("mocap");
  fs::remove_all(dir);
  CliProcess mocap({"mocap", "--calib", rig.string(), "--videos", videos.string(), "--frames", frames, "--pose-model",
                    pose_model, "--out", dir.string(), "--json"},
                   tmp("mocap.json"), tmp("mocap.err"));
  EXPECT_EQ(mocap.wait(600), 0) << "mocap failed: see " << tmp("mocap.err");
  return dir / "poses3d.jsonl";
}

/// The distributed run's fused sets against `mocap` on the same first n frame sets: its video-time
/// stamps t against the sensors' start + t / speed, the 3D joints within 3 cm (median), as many long tracks.
void expect_as_mocap(const std::vector<Poses3dFrame>& fused, const fs::path& rig, const fs::path& videos, long n,
                     const std::string& pose_model, Stamp start, double speed_factor) {
  const fs::path mocap_poses = run_mocap(rig, videos, std::to_string(n), pose_model);
  Poses3dCompareOptions co;
  co.b_offset_ns = start;
  co.b_scale = speed_factor;
  const Poses3dComparison c = compare_poses3d(read_poses3d(mocap_poses), fused, co);
  std::printf(
      "vs mocap: %ld of %ld / %ld frames matched, %ld person pairs, %ld joint pairs, median %.4f m; long tracks %d / "
      "%d\n",
      c.matched_frames, c.frames_a, c.frames_b, c.person_pairs, c.joint_pairs, c.median_joint_distance_m,
      c.long_tracks_a, c.long_tracks_b);
  EXPECT_EQ(c.frames_a, n);
  EXPECT_GE(c.matched_frames, long(fused.size()) - 1) << "fused sets without a mocap frame at their instant";
  EXPECT_GE(c.person_pairs, 2 * c.matched_frames * 8 / 10) << "both participants paired in most frames";
  EXPECT_LE(c.median_joint_distance_m, 0.03) << "the distributed 3D joints are not mocap's";
  EXPECT_EQ(c.long_tracks_b, c.long_tracks_a) << "a different number of long tracks than mocap";
  fs::remove_all(mocap_poses.parent_path());
  for (const auto& f : {tmp("mocap.json"), tmp("mocap.err")}) fs::remove(f);
}

TEST(DistributedPlayback, FourRecordedSensorsAndABackendTrackBothParticipants) {
  ES_REQUIRE_FILE(det_model, test::model_path("centernet"));
  ES_REQUIRE_FILE(pose_model, test::model_path("movenet-lightning"));
  ES_REQUIRE_DATA(videos, "pose2sim-video/videos");
  // The Pose2Sim TOML of the same four Qualisys cameras (cam_0k ↔ videos/cam0k.mp4, 1088 × 1920).
  ES_REQUIRE_DATA(rig, "pose2sim-demo/calibration/Calib_qualisys.toml");
  // Below Linux's ephemeral port range, apart from test_net's 23200–23800.
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(24000 + getpid() % 300 * 2);
  const fs::path poses = tmp("poses3d.jsonl"), be_out = tmp("backend.json"), be_err = tmp("backend.err");
  // A slow playback: four CPU sensors share this machine's two cores and must each finish a frame within
  // its period (1 / (60 fps · speed)) to stay in step; 24 frames = 0.4 s of the recording.
  const double speed_factor = 0.01;
  const long n = 24;
  const std::string speed = "0.01", frames = std::to_string(n);
  const std::string model_name = "lightning";  // the live sensors' default, given to both sides
  CliProcess backend({"backend", "--rig", rig.string(), "--listen", endpoint, "--viewer-port", "-1", "--poses-out",
                      poses.string(), "--json"},
                     be_out, be_err);
  // Every sensor connects and loads its networks before the common start (no frame lost to the
  // publisher's slow join); one that is late plays catch-up and its late frames are counted.
  const Stamp start = system_clock_ns() + 20'000'000'000;
  std::vector<std::unique_ptr<CliProcess>> sensors;
  std::vector<fs::path> outs;
  for (int k = 1; k <= 4; ++k) {
    const std::string id = "cam_0" + std::to_string(k);
    outs.push_back(tmp(id + ".json"));
    sensors.push_back(
        std::make_unique<CliProcess>(std::vector<std::string>{"sensor",
                                                              "--input",
                                                              (videos / ("cam0" + std::to_string(k) + ".mp4")).string(),
                                                              "--rig",
                                                              rig.string(),
                                                              "--id",
                                                              id,
                                                              "--backend",
                                                              endpoint,
                                                              "--start-at",
                                                              std::to_string(start),
                                                              "--speed",
                                                              speed,
                                                              "--frames",
                                                              frames,
                                                              "--threads",
                                                              "1",
                                                              "--pose-model",
                                                              model_name,
                                                              "--json"},
                                     outs.back(), tmp(id + ".err")));
  }
  for (auto& s : sensors) EXPECT_EQ(s->wait(600), 0);
  backend.terminate();
  ASSERT_EQ(backend.wait(30), 0);
  long late = 0;
  for (std::size_t k = 0; k < outs.size(); ++k) {
    const json r = read_json(outs[k]);
    ASSERT_TRUE(r.is_object()) << outs[k];
    EXPECT_EQ(r["frames"].get<long>(), n);
    EXPECT_EQ(r["network"]["poses_sent"].get<long>(), n);
    // Stamps: start + frame time / speed for every sensor alike, however late it ran. The frame time is
    // the container's presentation time (OpenCV reports it in ms, as a double): within 1 µs of i / 60.
    const auto& p = r["poses"];
    ASSERT_EQ(p.size(), std::size_t(n));
    for (std::size_t i = 0; i < p.size(); ++i)
      EXPECT_NEAR(double(p[i]["stamp"].get<Stamp>() - (start + from_seconds(double(i) / 60 / speed_factor))), 0.0, 1e3)
          << outs[k] << " frame " << i;
    late += r["playback"]["late_frames"].get<long>();
    std::printf("%s: late frames %ld, max lag %.2f s\n", outs[k].filename().c_str(),
                r["playback"]["late_frames"].get<long>(), r["playback"]["max_lag_s"].get<double>());
  }
  const std::vector<Poses3dFrame> fused = read_poses3d(poses);
  // Sensors that fell behind their schedule send frame k after the others' k + 1: the backend's sync
  // (max_wait 0.1 s of stamps) then fuses sets without them, and fusion cannot be judged. Measured here:
  // a CPU sensor needs ≈ 0.1 s per frame plus 0.4 s per detector run, and other work shares the cores.
  if (late > n) {  // more than a quarter of the 4 · n frames
    for (const auto& f : outs) fs::remove(f);
    for (const auto& f : {poses, be_out, be_err}) fs::remove(f);
    GTEST_SKIP() << late << " of " << 4 * n
                 << " frames ran behind their schedule: the machine is too busy to judge fusion";
  }
  ASSERT_GE(fused.size(), 20u) << "the backend fused too few frame sets";
  // Both participants (the third person walks by at the back): two tracks in ≥ 80 % of the fused sets.
  const std::vector<int> long_ids = long_tracks(fused, 0.8);
  EXPECT_GE(long_ids.size(), 2u);
  std::printf("%zu fused sets, %zu tracks in >= 80 %% of them, %ld of %ld frames late\n", fused.size(), long_ids.size(),
              late, 4 * n);
  for (const auto& f : fused) {
    EXPECT_GE(f.stamp, start);
    const double k = to_seconds(f.stamp - start) * 60 * speed_factor;  // the frame index of the set's stamp
    EXPECT_NEAR(k, std::round(k), 1e-3) << "a fused set off the frame grid: " << f.stamp;
  }
  expect_as_mocap(fused, rig, videos, n, model_name, start, speed_factor);
  for (const auto& f : outs) fs::remove(f);
  for (const auto& f : {poses, be_out, be_err}) fs::remove(f);
}

}  // namespace
}  // namespace edgescene::io
