// The PLY / PCD writers (pointcloud_io.hpp); the readers are in pointcloud_io.cpp.
#include <cstring>
#include <sstream>
#include <fstream>
#include <stdexcept>
#include <string>

#include "eval/datasets/pointcloud_io.hpp"

namespace edgescene::eval {

namespace {
[[noreturn]] void fail(const std::filesystem::path& p, const std::string& why) {
  throw std::runtime_error(p.string() + ": " + why);
}
}  // namespace

namespace {
void check_sizes(const std::filesystem::path& path, const PointCloudData& c) {
  const std::size_t n = c.points.size();
  if ((!c.colors.empty() && c.colors.size() != n) || (!c.labels.empty() && c.labels.size() != n) ||
      (!c.probs.empty() && c.probs.size() != n))
    fail(path, "colour/label/prob arrays do not match the point count");
}
template <typename T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
void write_file(const std::filesystem::path& path, const std::string& s) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) fail(path, "cannot write");
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
  if (!f) fail(path, "write failed");
}
}  // namespace

void write_ply(const std::filesystem::path& path, const PointCloudData& c, Encoding enc) {
  check_sizes(path, c);
  const bool col = !c.colors.empty(), lab = !c.labels.empty(), pr = !c.probs.empty();
  std::ostringstream h;
  h << "ply\nformat " << (enc == Encoding::kAscii ? "ascii" : "binary_little_endian") << " 1.0\n"
    << "comment edgescene semantic map\nelement vertex " << c.points.size()
    << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (col) h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (lab) h << "property int label\n";
  if (pr) h << "property float prob\n";
  h << "end_header\n";
  std::string s = h.str();
  std::ostringstream t;
  t.precision(9);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const auto& p = c.points[i];
    if (enc == Encoding::kAscii) {
      t << p.x() << ' ' << p.y() << ' ' << p.z();
      if (col) t << ' ' << int(c.colors[i][0]) << ' ' << int(c.colors[i][1]) << ' ' << int(c.colors[i][2]);
      if (lab) t << ' ' << c.labels[i];
      if (pr) t << ' ' << c.probs[i];
      t << '\n';
    } else {
      put(s, p.x()), put(s, p.y()), put(s, p.z());
      if (col) s.append(reinterpret_cast<const char*>(c.colors[i].data()), 3);
      if (lab) put(s, static_cast<std::int32_t>(c.labels[i]));
      if (pr) put(s, c.probs[i]);
    }
  }
  write_file(path, s + t.str());
}

void write_pcd(const std::filesystem::path& path, const PointCloudData& c, Encoding enc) {
  check_sizes(path, c);
  const bool col = !c.colors.empty(), lab = !c.labels.empty(), pr = !c.probs.empty();
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z" << (col ? " rgb" : "")
    << (lab ? " label" : "") << (pr ? " prob" : "") << "\nSIZE 4 4 4" << (col ? " 4" : "") << (lab ? " 4" : "")
    << (pr ? " 4" : "") << "\nTYPE F F F" << (col ? " U" : "") << (lab ? " I" : "") << (pr ? " F" : "")
    << "\nCOUNT 1 1 1" << (col ? " 1" : "") << (lab ? " 1" : "") << (pr ? " 1" : "") << "\nWIDTH " << c.points.size()
    << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << c.points.size() << "\nDATA "
    << (enc == Encoding::kAscii ? "ascii" : "binary") << "\n";
  std::string s = h.str();
  std::ostringstream t;
  t.precision(9);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const auto& p = c.points[i];
    const std::uint32_t rgb =
        col ? (std::uint32_t(c.colors[i][0]) << 16 | std::uint32_t(c.colors[i][1]) << 8 | c.colors[i][2]) : 0;
    if (enc == Encoding::kAscii) {
      t << p.x() << ' ' << p.y() << ' ' << p.z();
      if (col) t << ' ' << rgb;
      if (lab) t << ' ' << c.labels[i];
      if (pr) t << ' ' << c.probs[i];
      t << '\n';
    } else {
      put(s, p.x()), put(s, p.y()), put(s, p.z());
      if (col) put(s, rgb);
      if (lab) put(s, static_cast<std::int32_t>(c.labels[i]));
      if (pr) put(s, c.probs[i]);
    }
  }
  write_file(path, s + t.str());
}

}  // namespace edgescene::eval
