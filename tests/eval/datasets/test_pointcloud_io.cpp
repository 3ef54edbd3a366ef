#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "eval/datasets/pointcloud_io.hpp"
#include "test_data.hpp"

namespace edgescene::eval {
namespace {

PointCloudData sample() {
  PointCloudData c;
  for (int i = 0; i < 50; ++i) {
    c.points.emplace_back(0.1f * i, -0.37f * i, 1.0f + 0.001f * i);
    c.colors.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(255 - i), 7});
    c.labels.push_back(i % 16);
    c.probs.push_back(0.5f + 0.01f * i);
  }
  c.width = 50;
  return c;
}

void expect_same(const PointCloudData& a, const PointCloudData& b, float tol) {
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.colors.size(), b.colors.size());
  ASSERT_EQ(a.labels, b.labels);
  ASSERT_EQ(a.probs.size(), b.probs.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_LT((a.points[i] - b.points[i]).norm(), tol);
    EXPECT_EQ(a.colors[i], b.colors[i]);
    EXPECT_NEAR(a.probs[i], b.probs[i], tol);
  }
}

TEST(PointCloudIo, PlyAndPcdRoundTripsAsciiAndBinary) {
  const auto dir = std::filesystem::temp_directory_path();
  const PointCloudData c = sample();
  for (Encoding e : {Encoding::kAscii, Encoding::kBinary}) {
    write_ply(dir / "es_test.ply", c, e);
    expect_same(c, read_point_cloud(dir / "es_test.ply"), 1e-6f);
    write_pcd(dir / "es_test.pcd", c, e);
    expect_same(c, read_point_cloud(dir / "es_test.pcd"), 1e-6f);
  }
  std::filesystem::remove(dir / "es_test.ply");
  std::filesystem::remove(dir / "es_test.pcd");
}

TEST(PointCloudIo, BigEndianPlyWithDoublesFacesAndCustomLabel) {
  const auto path = std::filesystem::temp_directory_path() / "es_test_be.ply";
  {
    std::ofstream f(path, std::ios::binary);
    f << "ply\nformat binary_big_endian 1.0\ncomment made by hand\nelement vertex 2\nproperty double x\n"
         "property double y\nproperty double z\nproperty ushort class\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n";
    auto be = [&](auto v) {
      unsigned char b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      for (int k = sizeof v - 1; k >= 0; --k) f.put(static_cast<char>(b[k]));
    };
    be(1.5), be(-2.25), be(3.0), be(std::uint16_t{7});
    be(-0.5), be(0.25), be(10.0), be(std::uint16_t{2});
    f.put(3), be(std::int32_t{0}), be(std::int32_t{1}), be(std::int32_t{0});
  }
  const PointCloudData c = read_ply(path);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1.5f, -2.25f, 3.0f));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(-0.5f, 0.25f, 10.0f));
  EXPECT_EQ(c.labels, (std::vector<int>{7, 2}));
  EXPECT_TRUE(c.colors.empty());
  std::filesystem::remove(path);
}

TEST(PointCloudIo, TruncatedAndMalformedFilesThrow) {
  const auto dir = std::filesystem::temp_directory_path();
  write_ply(dir / "es_trunc.ply", sample(), Encoding::kBinary);
  std::filesystem::resize_file(dir / "es_trunc.ply", std::filesystem::file_size(dir / "es_trunc.ply") - 5);
  EXPECT_THROW(read_ply(dir / "es_trunc.ply"), std::runtime_error);
  write_pcd(dir / "es_trunc.pcd", sample(), Encoding::kBinary);
  std::filesystem::resize_file(dir / "es_trunc.pcd", std::filesystem::file_size(dir / "es_trunc.pcd") - 5);
  EXPECT_THROW(read_pcd(dir / "es_trunc.pcd"), std::runtime_error);
  {
    std::ofstream f(dir / "es_bad.ply");
    f << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n";
  }
  EXPECT_THROW(read_ply(dir / "es_bad.ply"), std::runtime_error);  // no y/z
  EXPECT_THROW(read_point_cloud(dir / "es_bad.xyz"), std::runtime_error);
  for (auto n : {"es_trunc.ply", "es_trunc.pcd", "es_bad.ply"}) std::filesystem::remove(dir / n);
}

// Found by fuzz/file_formats_fuzz.cpp: values that become integers were cast unchecked (undefined for
// NaN, negatives and values past the type): a packed colour, a PLY list length, a label.
TEST(PointCloudIo, ValuesThatBecomeIntegersAreChecked) {
  const auto dir = std::filesystem::temp_directory_path();
  auto read_text = [&](const std::string& name, const std::string& text) {
    {
      std::ofstream f(dir / name, std::ios::binary);
      f << text;
    }
    struct Remove {
      std::filesystem::path p;
      ~Remove() { std::filesystem::remove(p); }
    } remove{dir / name};
    return read_point_cloud(dir / name);
  };
  const std::string pcd_head =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
      "DATA ascii\n";
  for (const char* rgb : {"-1", "nan", "4294967296", "1e300"})
    EXPECT_THROW(read_text("es_rgb.pcd", pcd_head + "0 0 1 " + rgb + "\n"), std::runtime_error) << rgb;
  EXPECT_EQ(read_text("es_rgb.pcd", pcd_head + "0 0 1 16711680\n").colors[0][0], 255);  // 0xFF0000: red
  const std::string ply_head =
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\nproperty float label\nend_header\n";
  for (const char* n : {"-3", "nan", "1e300"})
    EXPECT_THROW(read_text("es_list.ply", ply_head + n + " 0 0 0\n0 0 1 2\n"), std::runtime_error) << n;
  EXPECT_EQ(read_text("es_list.ply", ply_head + "3 0 0 0\n0 0 1 2\n").labels[0], 2);
  EXPECT_EQ(read_text("es_list.ply", ply_head + "3 0 0 0\n0 0 1 1e12\n").labels[0], -1);  // no such class
}

// Found by the same fuzzer: green and blue without red wrote into colours never allocated.
TEST(PointCloudIo, SomeColourChannelsWithoutRedGiveColours) {
  const auto path = std::filesystem::temp_directory_path() / "es_green.ply";
  {
    std::ofstream f(path);
    f << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar green\nproperty uchar blue\nend_header\n0 0 1 10 20\n1 0 1 30 40\n";
  }
  const PointCloudData c = read_ply(path);
  std::filesystem::remove(path);
  ASSERT_EQ(c.colors.size(), 2u);
  EXPECT_EQ(c.colors[1][0], 0);
  EXPECT_EQ(c.colors[1][1], 30);
  EXPECT_EQ(c.colors[1][2], 40);
}

TEST(PointCloudIo, LzfLiteralsAndOverlappingBackReferences) {
  // "abcabcabcab": literal "abc" then a back reference of length 8 at distance 3.
  const std::uint8_t in[] = {2, 'a', 'b', 'c', (8 - 2) << 5, 2};
  const auto out = lzf_decompress(in, sizeof in, 11);
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcabcabcab");
  EXPECT_THROW(lzf_decompress(in, sizeof in, 12), std::runtime_error);
  const std::uint8_t bad[] = {0, 'a', (1 << 5), 9};
  EXPECT_THROW(lzf_decompress(bad, sizeof bad, 4), std::runtime_error);
}

TEST(PointCloudIo, RealBinaryCompressedKinectPcd) {
  ES_REQUIRE_DATA(path, "rgbd/pcl-grabber/pcd/frame_20121214T142255.814212.pcd");
  const PointCloudData c = read_pcd(path);
  ASSERT_EQ(c.points.size(), 640u * 480u);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  ASSERT_EQ(c.colors.size(), c.points.size());
  // README: 88.3–88.4 % valid, depth 0.666–1.731 m (all frames), x = (u − 320)·z/525, y = (v − 240)·z/525.
  std::size_t finite = 0;
  double worst = 0, zmin = 1e9, zmax = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3f& p = c.points[std::size_t(v) * 640 + u];
      if (!p.allFinite()) continue;
      ++finite;
      zmin = std::min<double>(zmin, p.z());
      zmax = std::max<double>(zmax, p.z());
      worst = std::max(
          {worst, std::abs(p.x() - (u - 320.0) * p.z() / 525.0), std::abs(p.y() - (v - 240.0) * p.z() / 525.0)});
    }
  EXPECT_NEAR(double(finite) / c.points.size(), 0.8835, 0.002);
  EXPECT_GE(zmin, 0.666 - 1e-3);  // the README's range over the three frames
  EXPECT_LE(zmax, 1.731 + 1e-3);
  EXPECT_LT(zmin, 0.7);
  EXPECT_GT(zmax, 1.7);
  EXPECT_LT(worst, 1e-5);
}

// Files written on Windows: every line, the header's included, ends in "\r\n"; both readers share
// one header-line reader, which drops the '\r'.
TEST(PointCloudIo, CrlfLineEndingsReadLikeLf) {
  const auto dir = std::filesystem::temp_directory_path();
  const PointCloudData c = sample();
  for (const char* name : {"es_test_crlf.ply", "es_test_crlf.pcd"}) {
    const std::filesystem::path path = dir / name;
    if (path.extension() == ".ply")
      write_ply(path, c, Encoding::kAscii);
    else
      write_pcd(path, c, Encoding::kAscii);
    const PointCloudData lf = read_point_cloud(path);
    std::string text;
    {
      std::ifstream in(path, std::ios::binary);
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::string crlf;
    for (char ch : text) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
    ASSERT_GT(crlf.size(), text.size());
    std::ofstream(path, std::ios::binary) << crlf;
    const PointCloudData read = read_point_cloud(path);
    EXPECT_EQ(read.width, lf.width);
    EXPECT_EQ(read.height, lf.height);
    EXPECT_EQ(read.points.size(), c.points.size());
    EXPECT_TRUE(read.points == lf.points);  // bit for bit: the same values parsed
    EXPECT_EQ(read.colors, lf.colors);
    EXPECT_EQ(read.labels, lf.labels);
    EXPECT_EQ(read.probs, lf.probs);
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace edgescene::eval
