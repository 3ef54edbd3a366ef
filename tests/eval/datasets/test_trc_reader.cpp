#include "eval/datasets/trc_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "eval/datasets/pose2sim_result.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

const char* kTrc =
    "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "60\t60\t2\t2\tm\t60\t0\t2\n"
    "Frame#\tTime\tRHip\t\t\tNose\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "1\t0.0166\t1\t2\t3\t4\t5\t6\n"
    "2\t0.0333\t1.5\t2.5\t3.5\t\t\t\n";

TEST(TrcReader, ParsesHeaderMarkersAndRowsWithEmptyFieldsAsNaN) {
  const TrcData d = parse_trc(kTrc, "x.trc");
  EXPECT_EQ(d.data_rate, 60);
  EXPECT_EQ(d.units, "m");
  ASSERT_EQ(d.marker_names.size(), 2u);
  EXPECT_EQ(d.marker_index("Nose"), 1);
  EXPECT_EQ(d.marker_index("LHip"), -1);
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.frames[0].frame, 1);
  EXPECT_DOUBLE_EQ(d.frames[0].markers[1].z(), 6);
  EXPECT_DOUBLE_EQ(d.frames[1].markers[0].x(), 1.5);
  EXPECT_TRUE(std::isnan(d.frames[1].markers[1].x()));
}

TEST(TrcReader, Pose2SimAxesMapTrcYUpToWorldZUp) {
  const auto persons = pose2sim_trc_persons(parse_trc(kTrc, "x.trc"));
  ASSERT_EQ(persons.size(), 2u);
  // TRC (X, Y, Z) = (1, 2, 3) is world (Z, X, Y) = (3, 1, 2).
  EXPECT_TRUE(persons[0].joints[kRHip].pos.isApprox(Eigen::Vector3d(3, 1, 2)));
  EXPECT_TRUE(persons[0].joints[kNose].valid());
  EXPECT_FALSE(persons[1].joints[kNose].valid());  // no value in that frame
  EXPECT_FALSE(persons[0].joints[kLHip].valid());  // not in the file
}

TEST(TrcReader, BadInputGivesAClearError) {
  EXPECT_THROW(parse_trc("hello\n", "a.trc"), std::runtime_error);
  EXPECT_THROW(parse_trc("PathFileType\t4\nDataRate\n60\nFrame#\tTime\tA\n\t\tX1\n1\t0\tabc\t0\t0\n", "b.trc"),
               std::runtime_error);
  EXPECT_THROW(read_trc("/nonexistent/file.trc"), std::runtime_error);
}

// Found by fuzz/file_formats_fuzz.cpp: a Frame# of "nan" was cast to int (undefined behaviour).
TEST(TrcReader, FrameNumberTimeAndInfinitiesAreChecked) {
  const std::string head = "PathFileType\t4\nDataRate\n60\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n";
  auto error = [&](const std::string& row) {
    try {
      parse_trc(head + row, "c.trc");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const char* frame : {"nan", "-1", "1.5", "1e300", "inf"})
    EXPECT_NE(error(std::string(frame) + "\t0\t1\t2\t3\n").find("c.trc:6"), std::string::npos) << frame;
  EXPECT_NE(error("1\tnan\t1\t2\t3\n").find("no time"), std::string::npos);
  EXPECT_NE(error("1\t0\t1\tinf\t3\n").find("not a finite number"), std::string::npos);
  EXPECT_EQ(error("7\t0.1\tnan\t2\t3\n"), "no error");  // a marker the frame lacks
  EXPECT_EQ(parse_trc(head + "7\t0.1\t1\t2\t3\n", "c.trc").frames[0].frame, 7);
}

TEST(TrcReader, ReadsPose2SimDemoResult) {
  ES_REQUIRE_DATA(dir, "pose2sim-demo/pose-3d");
  const auto files = list_trc_files(dir);
  ASSERT_EQ(files.size(), 2u);
  for (const auto& f : files) {
    const TrcData d = read_trc(f);
    EXPECT_EQ(d.marker_names.size(), 21u);
    ASSERT_EQ(d.frames.size(), 100u);
    // World z up, floor near 0: the persons' heads are above their ankles.
    const auto p = pose2sim_trc_persons(d);
    EXPECT_GT(p[50].joints[kNose].pos.z(), p[50].joints[kLAnkle].pos.z() + 0.4) << f;
  }
}

}  // namespace
}  // namespace edgescene::eval
