// poses3d JSON lines: the writer's format, the reader's round trip and errors, and the comparison of
// two runs (stamp mapping, person pairing, joint distance median, long tracks).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/poses3d_compare.hpp"
#include "io/poses3d_jsonl.hpp"
#include "test_data.hpp"

namespace edgescene::io {
namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_io", name); }

Person3D person(int id, const Eigen::Vector3d& at) {
  Person3D p;
  p.id = id;
  for (int j = 0; j < kNumJoints; ++j) p.joints[j].pos = at + Eigen::Vector3d(0, 0, 0.1 * j), p.joints[j].conf = 0.9;
  return p;
}

TEST(Poses3dJsonl, LineHasTheDocumentedKeysInOrderAndNullForMissingJoints) {
  Person3D p = person(7, {1, 2, 0});
  p.joints[3].conf = 0;  // not estimated
  const std::string line = poses3d_line(4, 123456789, {p});
  EXPECT_EQ(line.rfind(R"({"frame":4,"stamp_ns":123456789,"persons":[{)", 0), 0u) << line;
  const auto j = nlohmann::json::parse(line);
  ASSERT_EQ(j["persons"].size(), 1u);
  EXPECT_EQ(j["persons"][0]["id"].get<int>(), 7);
  ASSERT_EQ(j["persons"][0]["joints"].size(), std::size_t(kNumJoints));
  EXPECT_TRUE(j["persons"][0]["joints"][3].is_null());
  EXPECT_DOUBLE_EQ(j["persons"][0]["joints"][2][2].get<double>(), 0.2);
}

TEST(Poses3dJsonl, WrittenFramesReadBackExactly) {
  const fs::path f = tmp("roundtrip.jsonl");
  {
    Poses3dWriter w(f);
    w.write(1000, {person(1, {0.123456789, -2, 0}), person(2, {3, 4, 0})});
    w.write(2000, {});
    EXPECT_EQ(w.frames(), 2);
  }
  const auto r = read_poses3d(f);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].frame, 0);
  EXPECT_EQ(r[1].frame, 1);
  EXPECT_EQ(r[1].stamp, 2000);
  EXPECT_TRUE(r[1].persons.empty());
  ASSERT_EQ(r[0].persons.size(), 2u);
  ASSERT_TRUE(r[0].persons[0].joints[5]);
  EXPECT_EQ(r[0].persons[0].joints[5]->x(), 0.123456789);  // doubles survive the text round trip
  fs::remove(f);
}

TEST(Poses3dJsonl, ABadLineIsAnErrorNamingFileAndLine) {
  const fs::path f = tmp("bad.jsonl");
  std::ofstream(f) << poses3d_line(0, 1, {}) << "\n{\"frame\":1}\n";
  try {
    read_poses3d(f);
    FAIL() << "accepted a line without stamp_ns";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string() + ":2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_poses3d(tmp("missing.jsonl")), std::runtime_error);
  fs::remove(f);
}

/// Run a: two persons, 10 frames at 60 fps from stamp 0. Run b: the same instants played at speed 0.5
/// from `start` (stamps start + t / 0.5), ids swapped, every joint 2 cm off in x, person 2 missing in
/// 3 frames, and one extra frame off a's grid.
TEST(Poses3dCompare, PairsFramesByMappedStampAndPersonsByDistance) {
  const Stamp start = 1'700'000'000'000'000'000, dt = 16'666'667;
  std::vector<Poses3dFrame> a, b;
  const auto frame = [](long k, Stamp s, const std::vector<Person3D>& ps) {
    const std::string line = poses3d_line(k, s, ps);
    const fs::path f = tmp("one.jsonl");
    std::ofstream(f) << line << "\n";
    auto r = read_poses3d(f);
    fs::remove(f);
    return r.at(0);
  };
  for (long k = 0; k < 10; ++k) {
    a.push_back(frame(k, k * dt, {person(1, {0, 0, 0}), person(2, {2, 0, 0})}));
    std::vector<Person3D> pb{person(11, {2.02, 0, 0})};
    if (k >= 3) pb.push_back(person(10, {0.02, 0, 0}));
    b.push_back(frame(k, start + 2 * k * dt, pb));
  }
  b.push_back(frame(10, start + 2 * 10 * dt + 5 * dt, {person(10, {0, 0, 0})}));  // no frame of a there
  Poses3dCompareOptions o;
  o.b_offset_ns = start;
  o.b_scale = 0.5;
  const Poses3dComparison c = compare_poses3d(a, b, o);
  EXPECT_EQ(c.frames_a, 10);
  EXPECT_EQ(c.frames_b, 11);
  EXPECT_EQ(c.matched_frames, 10);
  EXPECT_EQ(c.person_pairs, 10 + 7);
  EXPECT_EQ(c.joint_pairs, 17 * kNumJoints);
  EXPECT_NEAR(c.median_joint_distance_m, 0.02, 1e-9);
  EXPECT_EQ(c.long_tracks_a, 2);
  EXPECT_EQ(c.long_tracks_b, 1);  // id 10 is in 8 of 11 frames (73 %), id 11 in 10 of 11
  // Without the stamp mapping nothing pairs.
  EXPECT_EQ(compare_poses3d(a, b).matched_frames, 0);
  // Persons farther apart than the bound are not the same person.
  o.max_person_distance_m = 0.01;
  EXPECT_EQ(compare_poses3d(a, b, o).person_pairs, 0);
}

}  // namespace
}  // namespace edgescene::io
