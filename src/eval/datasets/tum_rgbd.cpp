#include "eval/datasets/tum_rgbd.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace edgescene::eval {
namespace {

[[noreturn]] void fail(const std::filesystem::path& p, int line, const std::string& why) {
  throw std::runtime_error(p.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + why);
}

// Calls parse(stream of the line, line number) for every line that is not blank or a '#' comment.
template <typename Parse>
void for_each_line(const std::filesystem::path& path, Parse parse) {
  std::ifstream f(path);
  if (!f) fail(path, 0, "cannot open");
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    const auto i = line.find_first_not_of(" \t\r");
    if (i == std::string::npos || line[i] == '#') continue;
    std::istringstream ls(line);
    parse(ls, n);
  }
}

struct Stamped {
  double t = 0;
  std::filesystem::path file;
};

std::vector<Stamped> read_list(const std::filesystem::path& dir, const char* name) {
  const std::filesystem::path path = dir / name;
  std::vector<Stamped> out;
  for_each_line(path, [&](std::istringstream& ls, int n) {
    Stamped s;
    std::string file;
    if (!(ls >> s.t >> file) || !std::isfinite(s.t)) fail(path, n, "want \"timestamp file\"");
    s.file = dir / file;
    out.push_back(s);
  });
  std::stable_sort(out.begin(), out.end(), [](const Stamped& a, const Stamped& b) { return a.t < b.t; });
  return out;
}

struct PoseSample {
  double t = 0;
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

std::vector<PoseSample> read_groundtruth(const std::filesystem::path& path) {
  std::vector<PoseSample> out;
  for_each_line(path, [&](std::istringstream& ls, int n) {
    double t, tx, ty, tz, qx, qy, qz, qw;
    if (!(ls >> t >> tx >> ty >> tz >> qx >> qy >> qz >> qw)) fail(path, n, "want \"timestamp tx ty tz qx qy qz qw\"");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (!std::isfinite(t) || !std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-3)
      fail(path, n, "not a finite timestamp and unit quaternion");
    out.push_back({t, Eigen::Vector3d(tx, ty, tz), q.normalized()});
  });
  std::stable_sort(out.begin(), out.end(), [](const PoseSample& a, const PoseSample& b) { return a.t < b.t; });
  return out;
}

// Linear in position, slerp in rotation, between the samples around t (exact at a sample).
std::optional<Eigen::Isometry3d> pose_at(const std::vector<PoseSample>& gt, double t, double max_gap) {
  if (gt.empty()) return std::nullopt;
  const auto hi = std::lower_bound(gt.begin(), gt.end(), t, [](const PoseSample& s, double v) { return s.t < v; });
  const PoseSample* a = nullptr;
  const PoseSample* b = nullptr;
  if (hi != gt.end() && std::abs(hi->t - t) < 1e-9) {
    a = b = &*hi;
  } else {
    if (hi == gt.begin() || hi == gt.end()) return std::nullopt;  // outside the ground truth's span
    a = &*(hi - 1), b = &*hi;
    if (b->t - a->t > max_gap) return std::nullopt;
  }
  const double w = a == b ? 0 : (t - a->t) / (b->t - a->t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = a->q.slerp(w, b->q).toRotationMatrix();
  T.translation() = (1 - w) * a->p + w * b->p;
  return T;
}

}  // namespace

bool is_tum_rgbd(const std::filesystem::path& dir) {
  return std::filesystem::is_regular_file(dir / "rgb.txt") && std::filesystem::is_regular_file(dir / "depth.txt");
}

TumSequence open_tum_rgbd(const std::filesystem::path& dir, const TumOptions& o) {
  TumSequence s;
  s.dir = dir;
  // TUM's documented default calibration ("ROS default") unless the folder has intrinsics.txt.
  s.intrinsics = read_intrinsics_file(dir).value_or(RgbdIntrinsics{525.0, 525.0, 319.5, 239.5, 1.0 / 5000.0});
  const std::vector<Stamped> rgb = read_list(dir, "rgb.txt"), depth = read_list(dir, "depth.txt");
  if (rgb.empty()) fail(dir / "rgb.txt", 0, "no frames");
  std::vector<PoseSample> gt;
  if (std::filesystem::exists(dir / "groundtruth.txt")) gt = read_groundtruth(dir / "groundtruth.txt");
  for (const Stamped& c : rgb) {
    // Nearest depth stamp (the lists are sorted).
    const auto it =
        std::lower_bound(depth.begin(), depth.end(), c.t, [](const Stamped& d, double v) { return d.t < v; });
    const Stamped* best = nullptr;
    if (it != depth.end()) best = &*it;
    if (it != depth.begin() && (!best || c.t - (it - 1)->t < best->t - c.t)) best = &*(it - 1);
    if (!best || std::abs(best->t - c.t) > o.max_association_dt) {
      ++s.unmatched_rgb;
      continue;
    }
    s.frames.push_back({c.t, c.file, best->file, pose_at(gt, c.t, o.max_pose_gap)});
  }
  return s;
}

RgbdSequence as_rgbd_sequence(const TumSequence& tum) {
  RgbdSequence s;
  s.dir = tum.dir;
  s.name = tum.dir.filename().empty() ? tum.dir.parent_path().filename().string() : tum.dir.filename().string();
  s.intrinsics = tum.intrinsics;
  bool all_posed = !tum.frames.empty();
  for (const TumFrame& f : tum.frames) {
    s.depth_files.push_back(f.depth);
    all_posed = all_posed && f.T_world_camera.has_value();
  }
  if (all_posed)
    for (const TumFrame& f : tum.frames) s.T_world_camera.push_back(*f.T_world_camera);
  return s;
}

}  // namespace edgescene::eval
