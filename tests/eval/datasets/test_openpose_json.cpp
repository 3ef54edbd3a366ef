#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <map>

#include "core/calibration_import.hpp"
#include "eval/datasets/openpose_json.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

// 25 joints: joint j at (10 j, 20 j) with score 0.5, except those listed as missing (0, 0, 0).
std::string keypoints(std::initializer_list<int> missing = {}) {
  std::string s = "[";
  for (int j = 0; j < 25; ++j) {
    const bool miss = std::find(missing.begin(), missing.end(), j) != missing.end();
    s += (j ? ", " : "") +
         (miss ? std::string("0, 0, 0") : std::to_string(10 * j) + ", " + std::to_string(20 * j) + ", 0.5");
  }
  return s + "]";
}

std::string doc(const std::vector<std::string>& people) {
  std::string s = R"({"version": 1.3, "people": [)";
  for (std::size_t i = 0; i < people.size(); ++i)
    s += (i ? ", " : "") + std::string(R"({"person_id": [-1], "pose_keypoints_2d": )") + people[i] +
         R"(, "face_keypoints_2d": []})";
  return s + "]}";
}

TEST(OpenPoseJson, Body25MapsNeckAndMidHipAndDropsFeet) {
  const auto persons = parse_openpose_json(doc({keypoints({3})}), "f.json");
  ASSERT_EQ(persons.size(), 1u);
  const Person2D& p = persons[0];
  EXPECT_EQ(p.num_valid(), 18);  // 19 body joints, R-elbow (BODY_25 3) missing
  EXPECT_FALSE(p.keypoints[kRElbow].valid());
  EXPECT_DOUBLE_EQ(p.keypoints[kNeck].px.x(), 10);          // BODY_25 1
  EXPECT_DOUBLE_EQ(p.keypoints[kMidHip].px.y(), 160);       // BODY_25 8
  EXPECT_DOUBLE_EQ(p.keypoints[kLEar].px.x(), 180);         // BODY_25 18
  EXPECT_DOUBLE_EQ(p.keypoints[kRAnkle].conf, 0.5);         // BODY_25 11
  EXPECT_NEAR(p.keypoints[kRAnkle].cov(1, 1), 36.0, 1e-9);  // (3 px / 0.5)²
  EXPECT_DOUBLE_EQ(p.score, 0.5);
  EXPECT_DOUBLE_EQ(p.box[3], 20 * 18);  // the lowest kept joint is L-ear (18); feet dropped
}

TEST(OpenPoseJson, Body25BIsCocoFirst) {
  OpenPoseOptions o;
  o.format = OpenPoseFormat::kBody25B;
  const auto persons = parse_openpose_json(doc({keypoints()}), "f.json", o);
  ASSERT_EQ(persons.size(), 1u);
  EXPECT_EQ(persons[0].num_valid(), kNumCocoJoints);            // UpperNeck, HeadTop and feet dropped
  EXPECT_DOUBLE_EQ(persons[0].keypoints[kLEye].px.x(), 10);     // BODY_25B 1
  EXPECT_DOUBLE_EQ(persons[0].keypoints[kRAnkle].px.x(), 160);  // BODY_25B 16
  EXPECT_FALSE(persons[0].keypoints[kNeck].valid());
}

TEST(OpenPoseJson, EmptyKeypointListIsAccepted) {
  const std::string text = doc({"[]", keypoints()});
  EXPECT_EQ(parse_openpose_json(text, "f.json").size(), 1u);
  OpenPoseOptions keep_all;
  keep_all.min_joints = 0;
  const auto all = parse_openpose_json(text, "f.json", keep_all);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].num_valid(), 0);
  EXPECT_TRUE(parse_openpose_json(R"({"people": []})", "f.json").empty());
}

TEST(OpenPoseJson, ErrorsNameTheFile) {
  auto error_of = [](const std::string& text) {
    try {
      parse_openpose_json(text, "cam01.0007.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("{").find("cam01.0007.json: invalid JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"version": 1})").find("no 'people'"), std::string::npos);
  EXPECT_NE(error_of(doc({"[1, 2, 3]"})).find("person 0: pose_keypoints_2d holds 3 numbers"), std::string::npos);
  EXPECT_NE(error_of(doc({R"([1, "a", 3])"})).find("holds 3 numbers"), std::string::npos);
  std::string bad = keypoints();
  bad.replace(1, 1, "\"x\"");
  EXPECT_NE(error_of(doc({bad})).find("joint 0 is not numeric"), std::string::npos);
}

TEST(OpenPoseJson, SequenceRequiresEqualFrameCounts) {
  const auto root = std::filesystem::temp_directory_path() / ("es_openpose_" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  for (const char* cam : {"a", "b"}) std::filesystem::create_directories(root / cam);
  auto write = [&](const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; };
  for (int f = 0; f < 3; ++f) {
    write(root / "a" / ("a." + std::to_string(f) + ".json"), doc(std::vector<std::string>(f, keypoints())));
    write(root / "b" / ("b." + std::to_string(f) + ".json"), doc({}));
  }
  write(root / "a" / "notes.txt", "not a frame");
  const auto seq = read_openpose_sequence({root / "a", root / "b"}, {"A", "B"}, 60);
  ASSERT_EQ(seq.size(), 3u);
  for (std::size_t f = 0; f < 3; ++f) {
    ASSERT_EQ(seq[f].size(), 2u);
    EXPECT_EQ(seq[f][0].camera_id, "A");
    EXPECT_EQ(seq[f][0].persons.size(), f);  // sorted by name: frame f holds f persons
    EXPECT_TRUE(seq[f][1].persons.empty());
    EXPECT_EQ(seq[f][1].stamp, from_seconds(f / 60.0));
  }
  write(root / "b" / "b.3.json", doc({}));
  EXPECT_THROW(read_openpose_sequence({root / "a", root / "b"}, {"A", "B"}, 60), std::runtime_error);
  EXPECT_THROW(read_openpose_sequence({root / "a", root / "missing"}, {"A", "M"}, 60), std::runtime_error);
  std::filesystem::remove_all(root);
}

TEST(OpenPoseJsonData, Pose2SimDemoMatchesReadme) {
  ES_REQUIRE_DATA(dir, "pose2sim-demo");
  const Rig rig = import_pose2sim(dir / "calibration" / "Calib_qualisys.toml");
  ASSERT_EQ(rig.size(), 4u);
  const auto seq = read_pose2sim(dir, rig);
  ASSERT_EQ(seq.size(), 100u);
  // README: persons per frame cam01 3 (98 frames; 2 and 4 in one frame each), cam02 3, cam03 2,
  // cam04 2, counting entries; cam01.0001.json is one of the 3-entry frames, but one of its entries
  // has an empty keypoint list, which the default min_joints = 1 drops: 97 × 3, 2 × 2, 1 × 4.
  std::array<std::map<std::size_t, int>, 4> counts;
  for (const auto& frame : seq) {
    ASSERT_EQ(frame.size(), 4u);
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_EQ(frame[c].camera_id, rig.cameras[c].id);
      ++counts[c][frame[c].persons.size()];
      for (const auto& p : frame[c].persons) {
        EXPECT_FALSE(p.keypoints[kNeck].valid());  // BODY_25B has no neck
        EXPECT_GT(p.num_valid(), 5);
        // Portrait 1088 × 1920 image; coordinates may lie slightly outside (down to −49 px).
        EXPECT_GT(p.box[0], -60.0);
        EXPECT_LT(p.box[3], 1920.0 + 60);
      }
    }
  }
  EXPECT_EQ(counts[0][3], 97);
  EXPECT_EQ(counts[0][2], 2);
  EXPECT_EQ(counts[0][4], 1);
  EXPECT_EQ(seq[1][0].persons.size(), 2u);
  EXPECT_EQ(counts[1][3], 100);
  EXPECT_EQ(counts[2][2], 100);
  EXPECT_EQ(counts[3][2], 100);
  EXPECT_EQ(seq[99][0].stamp, from_seconds(99 / 60.0));
}

}  // namespace
}  // namespace edgescene::eval
