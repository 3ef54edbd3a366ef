// TRC writer: the OpenSim header, empty cells for missing markers, values that parse back, the y-up axes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <Eigen/Geometry>

#include "io/trc_writer.hpp"
#include "trc_parse.hpp"

namespace edgescene::io {
namespace {

TEST(TrcWriter, WritesTheOpenSimHeaderAndParsesBack) {
  const std::vector<std::string> names{"Nose", "LHip", "RHip"};
  std::vector<TrcRow> rows;
  for (int k = 0; k < 5; ++k) {
    TrcRow r;
    r.frame = 11 + k;
    r.time_s = (10 + k) / 60.0;
    r.markers = {Eigen::Vector3d(0.1 * k, -1.2345678, 1.7), std::nullopt, Eigen::Vector3d(-3, 2e-7 * k, 0.9)};
    if (k == 2) r.markers[0].reset();
    rows.push_back(r);
  }
  const auto path = std::filesystem::temp_directory_path() / ("es_trc_" + std::to_string(::getpid()) + ".trc");
  TrcOptions o;
  o.data_rate = 60;
  write_trc(path, names, rows, o);
  const test::ParsedTrc t = test::parse_trc(path.string());
  ASSERT_EQ(t.header_lines.size(), 5u);
  EXPECT_EQ(t.header_lines[0], "PathFileType\t4\t(X/Y/Z)\t" + path.filename().string());
  EXPECT_EQ(std::stod(t.meta.at("DataRate")), 60);
  EXPECT_EQ(std::stod(t.meta.at("CameraRate")), 60);
  EXPECT_EQ(t.meta.at("NumFrames"), "5");
  EXPECT_EQ(t.meta.at("NumMarkers"), "3");
  EXPECT_EQ(t.meta.at("Units"), "m");
  EXPECT_EQ(t.meta.at("OrigDataStartFrame"), "11");
  EXPECT_EQ(t.markers, names);
  EXPECT_EQ(t.header_lines[4], "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3");
  ASSERT_EQ(t.rows.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    const auto& row = t.rows[k];
    ASSERT_EQ(row.size(), 2u + 3 * names.size()) << k;
    EXPECT_EQ(*row[0], 11 + k);
    EXPECT_NEAR(*row[1], rows[k].time_s, 5e-7);
    for (std::size_t m = 0; m < names.size(); ++m) {
      const auto& want = rows[k].markers[m];
      for (int a = 0; a < 3; ++a) EXPECT_EQ(row[2 + 3 * m + a].has_value(), want.has_value()) << k << " " << m;
      if (!want) continue;
      const Eigen::Vector3d got(*row[2 + 3 * m], *row[3 + 3 * m], *row[4 + 3 * m]);
      // TRC Y is our up (z): (x, y, z) is written as (y, z, x); back within the 6 decimals.
      EXPECT_LT((from_trc_axes(got, true) - *want).cwiseAbs().maxCoeff(), 5.1e-7) << k << " " << m;
      EXPECT_DOUBLE_EQ(got.y(), std::round(want->z() * 1e6) / 1e6);
    }
  }
  std::filesystem::remove(path);
}

TEST(TrcWriter, AxesAreARotation) {
  const Eigen::Vector3d x(1, 2, 3);
  EXPECT_EQ(to_trc_axes(x, true), Eigen::Vector3d(2, 3, 1));
  EXPECT_EQ(from_trc_axes(to_trc_axes(x, true), true), x);
  EXPECT_EQ(to_trc_axes(x, false), x);
  // A cyclic permutation keeps handedness: e_x × e_y = e_z in both frames.
  const Eigen::Vector3d ex = to_trc_axes({1, 0, 0}, true), ey = to_trc_axes({0, 1, 0}, true),
                        ez = to_trc_axes({0, 0, 1}, true);
  EXPECT_EQ(ex.cross(ey), ez);
}

TEST(TrcWriter, RejectsInconsistentRowsAndUnwritablePaths) {
  TrcRow r;
  r.markers = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(trc_text("a.trc", {"A", "B"}, {r}), std::invalid_argument);
  EXPECT_THROW(write_trc("/nonexistent/dir/a.trc", {"A"}, {r}), std::runtime_error);
}

}  // namespace
}  // namespace edgescene::io
