// Snapshot files are replaced atomically: a writer killed mid-write (a partial .tmp beside the file)
// leaves the previous snapshot loadable, the next write replaces both; errors name the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "backend/map/snapshot.hpp"

namespace edgescene::map {
namespace {

namespace fs = std::filesystem;

VoxelMap map_of(int voxels) {
  VoxelMap m;
  for (int i = 0; i < voxels; ++i) m.state(m.find_or_insert({i, -i, 3})).occupancy = static_cast<std::int16_t>(100 + i);
  return m;
}

TEST(SnapshotFile, AKilledWriteLeavesThePreviousSnapshot) {
  const fs::path dir = fs::temp_directory_path() / ("edgescene_snapshot_file_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "map.esmap";
  save_snapshot(map_of(50), file);
  // What a kill -9 during the next write leaves: a partial temporary beside the snapshot.
  const auto next = encode_snapshot(map_of(80));
  std::ofstream(file.string() + ".tmp", std::ios::binary).write(reinterpret_cast<const char*>(next.data()), 100);
  VoxelMap loaded;
  load_snapshot(file, &loaded);
  EXPECT_EQ(loaded.size(), 50u);
  write_snapshot(next, file);  // the next write truncates the leftover and replaces the snapshot
  load_snapshot(file, &loaded);
  EXPECT_EQ(loaded.size(), 80u);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  // Errors say which file.
  try {
    write_snapshot(next, dir / "missing" / "map.esmap");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "missing").string()), std::string::npos) << e.what();
  }
  std::ofstream(file, std::ios::binary) << "ESVOXMAP but not really";
  try {
    load_snapshot(file, &loaded);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(loaded.size(), 80u) << "a refused file must not touch the map";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace edgescene::map
