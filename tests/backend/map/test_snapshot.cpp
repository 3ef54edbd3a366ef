#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "backend/map/integrate.hpp"
#include "backend/map/snapshot.hpp"
#include "map_test_util.hpp"

namespace edgescene::map {
namespace {

VoxelMap sample_map() {
  VoxelMap m;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-3.05, 40.05, 1.05);
  SemanticCloud c;
  test::add_x_plane(c, T, -1.0, 39.0, 41.0, 0.0, 2.0, semantic::kWall);
  test::add_box(c, T, {-2.0, 40.0, 0.0}, {-1.6, 40.4, 0.5}, semantic::kChair, 0.6f);
  for (int i = 0; i < 3; ++i) integrate(m, c, T);
  m.state(m.find_or_insert({1000000, -1000000, 5})).flags |= VoxelState::kPrior;  // far away, prior
  return m;
}

TEST(Snapshot, RoundTripIsBitIdentical) {
  const VoxelMap m = sample_map();
  ASSERT_GT(m.size(), 400u);
  const auto bytes = encode_snapshot(m);
  const VoxelMap back = decode_snapshot(bytes);
  EXPECT_EQ(encode_snapshot(back), bytes);
  ASSERT_EQ(back.size(), m.size());
  EXPECT_EQ(back.frame(), m.frame());
  EXPECT_EQ(back.resolution(), m.resolution());
  for (VoxelMap::Slot s = 0; s < m.size(); ++s) {
    const auto t = back.find_key(m.key(s));
    ASSERT_NE(t, VoxelMap::kNoSlot);
    EXPECT_EQ(back.state(t).occupancy, m.state(s).occupancy);
    EXPECT_EQ(back.state(t).count, m.state(s).count);
    EXPECT_EQ(back.state(t).flags, m.state(s).flags);
    EXPECT_EQ(back.geometry(t).mean, m.geometry(s).mean);
    EXPECT_TRUE(std::equal(back.codes(t).begin(), back.codes(t).end(), m.codes(s).begin()));
    EXPECT_TRUE(back.maybe_stored(back.index(t).x(), back.index(t).y(), back.index(t).z()));
  }
  // The file adapter too.
  const auto path = std::filesystem::temp_directory_path() / "edgescene_test_snapshot.esmap";
  save_snapshot(m, path);
  VoxelMap loaded;
  load_snapshot(path, &loaded);
  EXPECT_EQ(encode_snapshot(loaded), bytes);
  std::filesystem::remove(path);
}

TEST(Snapshot, CorruptOrTruncatedIsRefusedAndNothingIsLoaded) {
  const VoxelMap m = sample_map();
  const auto bytes = encode_snapshot(m);
  // Every flipped byte position class: magic, header, records, checksum.
  for (std::size_t pos :
       {std::size_t{2}, std::size_t{9}, std::size_t{30}, bytes.size() / 2, bytes.size() - 10, bytes.size() - 1}) {
    auto bad = bytes;
    bad[pos] ^= 0x40;
    EXPECT_THROW(decode_snapshot(bad), std::runtime_error) << "flipped byte " << pos;
  }
  auto flipped = bytes;
  flipped[bytes.size() / 2] ^= 1;
  try {
    decode_snapshot(flipped);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  for (std::size_t len : {std::size_t{0}, std::size_t{20}, bytes.size() - 1, bytes.size() / 3}) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + len);
    try {
      decode_snapshot(cut);
      FAIL() << len;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos);
    }
  }
  // load_snapshot leaves the target untouched on failure.
  const auto path = std::filesystem::temp_directory_path() / "edgescene_test_snapshot_bad.esmap";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(flipped.data()), static_cast<std::streamsize>(flipped.size()));
  }
  VoxelMap target = sample_map();
  const auto before = encode_snapshot(target);
  EXPECT_THROW(load_snapshot(path, &target), std::runtime_error);
  EXPECT_EQ(encode_snapshot(target), before);
  EXPECT_THROW(load_snapshot(path.string() + ".missing", &target), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace edgescene::map
