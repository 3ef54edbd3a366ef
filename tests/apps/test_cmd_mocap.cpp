// `edgescene mocap` on the real recordings (shared/data/pose2sim-video: 4 synchronised portrait videos and
// their Qualisys calibration): the acceptance run, byte-identical reruns, TRC files that parse back to the
// poses3d.jsonl coordinates, and a clear error or documented fallback for every kind of bad input.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/trc_parse.hpp"
#include "sensor/model_files.hpp"
#include "test_data.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

#define REQUIRE_MOCAP_INPUTS()                                                                   \
  ES_REQUIRE_FILE(det_model, edgescene::test::model_path("centernet"));                          \
  ES_REQUIRE_FILE(pose_model, edgescene::test::model_path("movenet-thunder")); /* the default */ \
  ES_REQUIRE_DATA(calib, "pose2sim-video/calibration/Calib.qca.txt");                            \
  ES_REQUIRE_DATA(videos, "pose2sim-video/videos")

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = edgescene::test::binary_dir() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

edgescene::test::CliResult mocap(const fs::path& calib, const std::string& videos, const std::string& extra) {
  return edgescene::test::run_cli("mocap --calib " + calib.string() + " --videos " + videos + " " + extra + " --json");
}

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// The full 100 frames: both participants tracked with one id each, the accuracy figures, the outputs.
TEST(CmdMocap, AcceptanceOnTheRealRecordings) {
  REQUIRE_MOCAP_INPUTS();
  const fs::path out = fresh_dir("mocap_full");
  const auto r = mocap(calib, videos.string(), "--out " + out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  const json s = json::parse(r.out);
  EXPECT_EQ(s["frames"].get<int>(), 100);
  EXPECT_EQ(s["cameras"].size(), 4u);
  ASSERT_EQ(s["joint_names"].size(), 19u);
  EXPECT_EQ(s["joint_names"][0], "nose");
  // Both participants: two tracks through ≥ 95 of the 100 frames. An id swap between them would show as
  // a jump of a track's pelvis (they are ≥ 0.5 m apart; 60 fps walking moves it ~3 cm a frame).
  int long_tracks = 0;
  for (const auto& t : s["tracks"])
    if (t["frames"].get<int>() >= 95) {
      ++long_tracks;
      EXPECT_LT(t["max_pelvis_step_m"].get<double>(), 0.25) << "track " << t["id"] << " jumps: an id swap?";
    }
  EXPECT_EQ(long_tracks, 2) << s["tracks"].dump();
  // The target: a 10 px median (measured 9.49 px with the default Thunder; the run is deterministic).
  EXPECT_LE(s["reproj_px"]["median"].get<double>(), 10.0) << s["reproj_px"].dump();
  EXPECT_GT(s["reproj_px"]["p90"].get<double>(), s["reproj_px"]["median"].get<double>());
  EXPECT_LE(s["bone_cv"].get<double>(), 0.05);
  EXPECT_GT(s["ms_per_frame"].get<double>(), 0);
  EXPECT_GT(s["ms_split"]["cnn"].get<double>(), 0);
  EXPECT_GT(s["ms_split"]["backend"].get<double>(), 0);
  for (const auto& c : s["cameras"]) EXPECT_GT(c["feedback_used"].get<long>(), 90) << c.dump();

  // poses3d.jsonl: one line per frame; every TRC row holds the same coordinates (TRC: y up, 6 decimals).
  std::ifstream jl(out / "poses3d.jsonl");
  std::map<int, std::map<int, json>> joints_of;  // track id → frame → joints
  std::string line;
  int lines = 0;
  while (std::getline(jl, line)) {
    const json f = json::parse(line);
    EXPECT_EQ(f["frame"].get<int>(), lines++);
    EXPECT_TRUE(f["stamp_ns"].is_number_integer());
    for (const auto& p : f["persons"]) {
      ASSERT_EQ(p["joints"].size(), 19u);
      joints_of[p["id"].get<int>()][f["frame"].get<int>()] = p["joints"];
    }
  }
  EXPECT_EQ(lines, 100);
  ASSERT_EQ(s["trc_files"].size(), joints_of.size());
  int compared = 0;
  for (const auto& [id, frames] : joints_of) {
    const auto trc = edgescene::test::parse_trc((out / ("P" + std::to_string(id) + ".trc")).string());
    ASSERT_EQ(trc.markers.size(), 19u);
    EXPECT_EQ(trc.markers[0], "nose");
    EXPECT_EQ(std::stod(trc.meta.at("DataRate")), 60);
    EXPECT_EQ(trc.meta.at("Units"), "m");
    EXPECT_EQ(std::stoul(trc.meta.at("NumFrames")), trc.rows.size());
    for (const auto& row : trc.rows) {
      const int k = static_cast<int>(*row[0]) - 1;
      const auto it = frames.find(k);
      for (int j = 0; j < 19; ++j) {
        const bool present = it != frames.end() && !it->second[j].is_null();
        ASSERT_EQ(row[2 + 3 * j].has_value(), present) << "track " << id << " frame " << k << " joint " << j;
        if (!present) continue;
        const auto& x = it->second[j];
        EXPECT_NEAR(*row[2 + 3 * j], x[1].get<double>(), 5.1e-7);  // TRC X = world y
        EXPECT_NEAR(*row[3 + 3 * j], x[2].get<double>(), 5.1e-7);  // TRC Y = world z (up)
        EXPECT_NEAR(*row[4 + 3 * j], x[0].get<double>(), 5.1e-7);  // TRC Z = world x
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 2 * 95 * 15);
}

TEST(CmdMocap, TwoRunsAreByteIdentical) {
  REQUIRE_MOCAP_INPUTS();
  // 62 frames: past the detector's second run (at frame 61: ~1 Hz at 60 fps).
  std::string first;
  for (int run = 0; run < 2; ++run) {
    const fs::path out = fresh_dir("mocap_repeat_" + std::to_string(run));
    const auto r = mocap(calib, videos.string(), "--frames 62 --out " + out.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string text = slurp(out / "poses3d.jsonl");
    EXPECT_EQ(count_lines(text), 62);
    EXPECT_NE(text.find("\"persons\":[{"), std::string::npos);
    if (run == 0)
      first = text;
    else
      EXPECT_TRUE(text == first) << "poses3d.jsonl differs between two runs";
  }
}

// A folder of links to the real videos under other names, plus whatever `extra` holds.
fs::path video_folder(const std::string& name, const fs::path& videos,
                      const std::vector<std::pair<std::string, std::string>>& links) {
  const fs::path d = fresh_dir(name);
  for (const auto& [from, to] : links) fs::create_symlink(videos / from, d / to);
  return d;
}

TEST(CmdMocap, BadInputIsAClearErrorOrADocumentedFallback) {
  REQUIRE_MOCAP_INPUTS();
  const auto one_line_error = [](const edgescene::test::CliResult& r, const std::string& part) {
    EXPECT_NE(r.rc, 0);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("terminate"), std::string::npos) << r.err;
  };
  // A missing video.
  one_line_error(mocap(calib, (videos / "cam01.mp4").string() + " " + (videos / "cam09.mp4").string(), "--frames 2"),
                 "cam09.mp4: cannot open video (missing)");
  // A corrupt video: a truncated copy of cam02 beside links to the others.
  const fs::path corrupt = video_folder(
      "mocap_corrupt", videos, {{"cam01.mp4", "cam01.mp4"}, {"cam03.mp4", "cam03.mp4"}, {"cam04.mp4", "cam04.mp4"}});
  const std::string bytes = slurp(videos / "cam02.mp4");
  std::ofstream(corrupt / "cam02.mp4", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  one_line_error(mocap(calib, corrupt.string(), "--frames 2"), "cam02.mp4: cannot open video");
  // A video of a camera the calibration does not have.
  const fs::path extra = video_folder(
      "mocap_extra", videos,
      {{"cam01.mp4", "cam01.mp4"}, {"cam02.mp4", "cam02.mp4"}, {"cam03.mp4", "cam03.mp4"}, {"cam04.mp4", "cam05.mp4"}});
  one_line_error(mocap(calib, extra.string(), "--frames 2"), "the calibration has no camera 'cam05'");
  // One video only: no 3D.
  one_line_error(mocap(calib, (videos / "cam01.mp4").string(), "--frames 2"), "3D needs at least two");

  // One camera fewer than the calibration: runs with the other three, says so.
  const fs::path three = video_folder(
      "mocap_three", videos, {{"cam01.mp4", "cam01.mp4"}, {"cam02.mp4", "cam02.mp4"}, {"cam03.mp4", "cam03.mp4"}});
  auto r = mocap(calib, three.string(), "--frames 3");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("camera 'cam04' has no video: running without it"), std::string::npos) << r.err;
  json s = json::parse(r.out);
  EXPECT_EQ(s["cameras"].size(), 3u);
  EXPECT_EQ(s["frames"].get<int>(), 3);
  // Videos named after no camera: matched by order, with a warning.
  const fs::path unnamed =
      video_folder("mocap_unnamed", videos,
                   {{"cam01.mp4", "a.mp4"}, {"cam02.mp4", "b.mp4"}, {"cam03.mp4", "c.mp4"}, {"cam04.mp4", "d.mp4"}});
  r = mocap(calib, unnamed.string(), "--frames 2");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("matched by order"), std::string::npos) << r.err;
  s = json::parse(r.out);
  ASSERT_EQ(s["cameras"].size(), 4u);
  EXPECT_EQ(s["cameras"][3]["id"], "cam04");
  EXPECT_NE(s["cameras"][3]["video"].get<std::string>().find("d.mp4"), std::string::npos);
  // Unnamed videos of another count cannot be matched.
  fs::remove(unnamed / "d.mp4");
  one_line_error(mocap(calib, unnamed.string(), "--frames 2"), "name the videos after the cameras");
}

}  // namespace
