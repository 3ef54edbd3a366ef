// A restarted backend: resumes from its --snapshot folder unless --prior-map says otherwise (and says
// which on stderr), snapshots every 10 s by default, refuses a corrupt resume file by name without
// overwriting it; frames stamped before its start are stale (net/stale_at_start.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "backend/map/snapshot.hpp"
#include "net/stale_at_start.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

map::VoxelMap map_of(int voxels) {
  map::VoxelMap m;
  for (int i = 0; i < voxels; ++i) m.state(m.find_or_insert({i, 2 * i, 7})).occupancy = 300;
  return m;
}

std::string endpoint() { return "tcp://127.0.0.1:" + std::to_string(25600 + getpid() % 150 * 2); }

TEST(BackendRestart, ResumesFromItsSnapshotUnlessAPriorMapIsGiven) {
  const fs::path dir = test::binary_dir() / ("test_restart_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  map::save_snapshot(map_of(37), dir / "map.esmap");
  map::save_snapshot(map_of(11), dir / "prior.esmap");
  const std::string base = "backend --rig sim:4 --listen " + endpoint() +
                           " --viewer-port -1 --duration 0.3 --json --snapshot " + dir.string();

  auto r = test::run_cli(base);
  ASSERT_EQ(r.rc, 0) << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["map_voxels"].get<long>(), 37) << "not resumed";
  EXPECT_EQ(j["snapshot_period_s"].get<double>(), 10.0) << "periodic snapshots are the default";
  EXPECT_NE(r.err.find("resuming from " + (dir / "map.esmap").string() + " (37 voxels)"), std::string::npos) << r.err;

  r = test::run_cli(base + " --prior-map " + (dir / "prior.esmap").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["map_voxels"].get<long>(), 11) << "--prior-map wins";
  EXPECT_NE(r.err.find("not resuming from"), std::string::npos) << r.err;
  map::VoxelMap written;
  map::load_snapshot(dir / "map.esmap", &written);
  EXPECT_EQ(written.size(), 11u) << "the exit snapshot is the map it ran with";

  std::ofstream(dir / "map.esmap", std::ios::binary) << "ESVOXMAP torn";
  r = test::run_cli(base);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("cannot resume: " + (dir / "map.esmap").string()), std::string::npos) << r.err;
  EXPECT_EQ(fs::file_size(dir / "map.esmap"), 13u) << "a refused resume file must be left as it was";

  r = test::run_cli("backend --rig sim:4 --snapshot-period 1 --duration 0.1");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("--snapshot-period needs --snapshot DIR"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(BackendRestart, FramesStampedBeforeTheStartAreStale) {
  const Stamp start = 1'000'000'000'000'000'000;
  EXPECT_TRUE(stale_at_start(start - from_seconds(1.5), start, 1.0));
  EXPECT_TRUE(stale_at_start(start - from_seconds(300), start, 1.0));
  EXPECT_FALSE(stale_at_start(start - from_seconds(0.5), start, 1.0)) << "a frame in flight at the start is not stale";
  EXPECT_FALSE(stale_at_start(start + from_seconds(0.1), start, 1.0));
  EXPECT_FALSE(stale_at_start(start - from_seconds(300), start, 0.0)) << "limit 0: off";
  EXPECT_FALSE(stale_at_start(start - from_seconds(1.0), start, 1.0)) << "exactly at the limit is kept";
}

}  // namespace
}  // namespace edgescene::net
