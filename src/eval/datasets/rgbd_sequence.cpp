#include "eval/datasets/rgbd_sequence.hpp"

#include <png.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace edgescene::eval {

namespace {

[[noreturn]] void fail(const std::filesystem::path& p, const std::string& why) {
  throw std::runtime_error(p.string() + ": " + why);
}

DepthImage read_png16(const std::filesystem::path& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) fail(path, "cannot open");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) fail(path, "libpng initialisation failed");
  DepthImage img;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(path, "corrupt PNG");
  }
  png_init_io(png, f.get());
  png_read_info(png, info);
  const int depth = png_get_bit_depth(png, info), color = png_get_color_type(png, info);
  if (color != PNG_COLOR_TYPE_GRAY || (depth != 16 && depth != 8)) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(path, "want a 16-bit (or 8-bit) grayscale depth PNG");
  }
  if (depth == 16) png_set_swap(png);  // PNG stores big-endian; little-endian uint16 in memory
  img.width = static_cast<int>(png_get_image_width(png, info));
  img.height = static_cast<int>(png_get_image_height(png, info));
  img.raw.assign(static_cast<std::size_t>(img.width) * img.height, 0);
  std::vector<std::uint8_t> row8;
  if (depth == 16) {
    rows.resize(img.height);
    for (int v = 0; v < img.height; ++v)
      rows[v] = reinterpret_cast<png_bytep>(img.raw.data() + std::size_t(v) * img.width);
    png_read_image(png, rows.data());
  } else {
    row8.resize(img.width);
    for (int v = 0; v < img.height; ++v) {
      png_read_row(png, row8.data(), nullptr);
      std::copy(row8.begin(), row8.end(), img.raw.begin() + std::size_t(v) * img.width);
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return img;
}

DepthImage read_pgm(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open");
  auto token = [&]() {
    std::string t;
    char ch;
    while (f.get(ch)) {
      if (ch == '#') {
        std::string skip;
        std::getline(f, skip);
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(ch))) {
        if (!t.empty()) break;
        continue;
      }
      t += ch;
    }
    return t;
  };
  if (token() != "P5") fail(path, "not a binary PGM (P5)");
  DepthImage img;
  try {
    img.width = std::stoi(token());
    img.height = std::stoi(token());
  } catch (...) {
    fail(path, "bad PGM header");
  }
  const int maxval = std::stoi(token());
  if (img.width <= 0 || img.height <= 0 || maxval <= 0 || maxval > 65535) fail(path, "bad PGM header");
  const int bytes = maxval > 255 ? 2 : 1;
  const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
  std::vector<std::uint8_t> data(n * bytes);
  f.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size()));
  if (static_cast<std::size_t>(f.gcount()) != data.size()) fail(path, "truncated PGM data");
  img.raw.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    img.raw[i] = bytes == 2 ? static_cast<std::uint16_t>(data[2 * i] << 8 | data[2 * i + 1]) : data[i];
  return img;
}

}  // namespace

DepthImage read_depth_image(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return read_png16(path);
  if (ext == ".pgm") return read_pgm(path);
  fail(path, "unsupported depth image format (want .png or .pgm)");
}

std::vector<Eigen::Isometry3d> read_pose_file(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) fail(path, "cannot open");
  std::vector<Eigen::Isometry3d> poses;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::istringstream ls(line);
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(ls >> tx >> ty >> tz >> qx >> qy >> qz >> qw))
      fail(path, "line " + std::to_string(n) + ": want tx ty tz qx qy qz qw");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (std::abs(q.norm() - 1.0) > 1e-3) fail(path, "line " + std::to_string(n) + ": quaternion is not unit");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(tx, ty, tz);
    poses.push_back(T);
  }
  return poses;
}

std::optional<RgbdIntrinsics> read_intrinsics_file(const std::filesystem::path& dir) {
  std::ifstream k(dir / "intrinsics.txt");
  if (!k) return std::nullopt;
  RgbdIntrinsics K;
  if (!(k >> K.fx >> K.fy >> K.cx >> K.cy >> K.depth_scale))
    fail(dir / "intrinsics.txt", "want fx fy cx cy depth_scale");
  return K;
}

RgbdSequence open_rgbd_sequence(const std::filesystem::path& dir, RgbdPoses poses) {
  RgbdSequence s;
  s.dir = dir;
  s.name = dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  const auto depth_dir = dir / "depth";
  if (!std::filesystem::is_directory(depth_dir)) fail(dir, "no depth/ folder");
  for (const auto& e : std::filesystem::directory_iterator(depth_dir)) {
    const auto ext = e.path().extension().string();
    if (ext == ".png" || ext == ".pgm") s.depth_files.push_back(e.path());
  }
  if (s.depth_files.empty()) fail(depth_dir, "no .png or .pgm depth images");
  auto num = [](const std::filesystem::path& p) {
    try {
      return std::stol(p.stem().string());
    } catch (...) {
      return -1L;
    }
  };
  std::sort(s.depth_files.begin(), s.depth_files.end(),
            [&](const auto& a, const auto& b) { return num(a) != num(b) ? num(a) < num(b) : a < b; });
  if (poses == RgbdPoses::kRequired || std::filesystem::exists(dir / "pose.txt")) {
    s.T_world_camera = read_pose_file(dir / "pose.txt");
    if (s.T_world_camera.size() != s.depth_files.size())
      fail(dir, std::to_string(s.T_world_camera.size()) + " poses for " + std::to_string(s.depth_files.size()) +
                    " depth images");
  }
  if (const auto K = read_intrinsics_file(dir)) {
    s.intrinsics = *K;
  } else if (s.depth_files.front().extension() == ".png") {
    s.intrinsics = {481.2, -480.0, 319.5, 239.5, 1.0 / 5000.0};  // ICL-NUIM (slambook2 ch12)
  } else {
    s.intrinsics = {518.0, 519.0, 325.5, 253.5, 1.0 / 1000.0};  // Kinect (slambook2 ch5)
  }
  return s;
}

Eigen::Vector3d estimate_up(const RgbdSequence& seq) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  const double sign = seq.intrinsics.fy < 0 ? 1.0 : -1.0;  // image up is −v; fy < 0 flips it
  for (const auto& T : seq.T_world_camera) up += T.linear() * Eigen::Vector3d(0, sign, 0);
  return up.norm() > 1e-9 ? up.normalized() : Eigen::Vector3d::UnitZ();
}

}  // namespace edgescene::eval
