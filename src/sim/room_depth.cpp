#include "sim/room_depth.hpp"

#include "core/look_at.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_map>

namespace edgescene::sim {

using semantic::ClassId;

RoomScene furnished_room() {
  RoomScene s;
  auto box = [&](double x0, double y0, double z0, double x1, double y1, double z1, int c) {
    s.boxes.push_back({{x0, y0, z0}, {x1, y1, z1}, c});
  };
  box(2.2, 1.9, 0.70, 3.8, 2.8, 0.75, semantic::kTable);     // table top
  box(2.25, 1.95, 0.0, 2.35, 2.05, 0.70, semantic::kTable);  // legs
  box(3.65, 1.95, 0.0, 3.75, 2.05, 0.70, semantic::kTable);
  box(2.25, 2.65, 0.0, 2.35, 2.75, 0.70, semantic::kTable);
  box(3.65, 2.65, 0.0, 3.75, 2.75, 0.70, semantic::kTable);
  for (double x : {2.5, 3.2}) {  // chairs: seat + backrest, on both sides of the table
    box(x, 1.35, 0.0, x + 0.45, 1.8, 0.45, semantic::kChair);
    box(x, 1.30, 0.45, x + 0.45, 1.38, 0.95, semantic::kChair);
    box(x, 2.9, 0.0, x + 0.45, 3.35, 0.45, semantic::kChair);
    box(x, 3.32, 0.45, x + 0.45, 3.40, 0.95, semantic::kChair);
  }
  box(5.4, 0.5, 0.0, 6.0, 2.3, 1.9, semantic::kTable);       // cabinet against the far wall
  box(2.9, 2.2, 0.75, 3.4, 2.25, 1.1, semantic::kComputer);  // monitor on the table
  box(0.8, 4.4, 0.0, 1.1, 4.7, 1.7, semantic::kLamp);        // floor lamp
  box(5.5, 4.3, 0.0, 5.85, 4.65, 0.6, semantic::kTrashbin);
  box(4.6, 3.9, 0.0, 5.1, 4.4, 0.4, semantic::kBox);
  box(5.97, 3.0, 0.0, 6.0, 3.9, 2.1, semantic::kDoor);     // door in the far wall
  box(2.0, 4.97, 0.9, 3.6, 5.0, 2.2, semantic::kWindow);   // window in the side wall
  box(1.6, 0.9, 0.0, 2.0, 1.25, 1.75, semantic::kPerson);  // a standing person
  return s;
}

Eigen::Isometry3d d455_bench_pose() { return look_at({0.25, 2.5, 2.6}, {4.0, 2.5, 0.85}); }

namespace {

// Slab test: entry distance of the ray into the box, +inf when missed.
double hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d, const Box& b) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double ta = (b.min[a] - o[a]) * inv_d[a], tb = (b.max[a] - o[a]) * inv_d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t0 > 0 ? t0 : std::numeric_limits<double>::infinity();
}

}  // namespace

DepthFrame render_depth(const RoomScene& scene, const Eigen::Isometry3d& T, const DepthCameraOptions& opt) {
  DepthFrame f;
  f.width = opt.width;
  f.height = opt.height;
  f.T_world_camera = T;
  f.camera = opt;
  f.depth.assign(static_cast<std::size_t>(opt.width) * opt.height, 0.f);
  f.label.assign(f.depth.size(), -1);
  std::mt19937 rng(opt.seed);
  std::normal_distribution<double> gauss(0, 1);
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d o = T.translation();
  for (int v = 0; v < opt.height; ++v)
    for (int u = 0; u < opt.width; ++u) {
      const Eigen::Vector3d dc((u - opt.cx) / opt.fx, (v - opt.cy) / opt.fy, 1.0);  // z = 1: t is depth
      const Eigen::Vector3d d = R * dc;
      const Eigen::Vector3d inv_d = d.cwiseInverse();
      // Inside of the room: the nearest exit plane.
      double t = std::numeric_limits<double>::infinity();
      int cls = semantic::kWall;
      for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        const double ta = ((d[a] > 0 ? scene.room_max[a] : scene.room_min[a]) - o[a]) * inv_d[a];
        if (ta > 0 && ta < t) {
          t = ta;
          cls = a == 2 ? (d[a] > 0 ? semantic::kCeiling : semantic::kFloor) : semantic::kWall;
        }
      }
      for (const Box& b : scene.boxes) {
        const double tb = hit_box(o, inv_d, b);
        if (tb < t) t = tb, cls = b.cls;
      }
      if (opt.noise_sigma_z2 > 0) t += opt.noise_sigma_z2 * t * t * gauss(rng);
      if (!(t >= opt.min_depth && t <= opt.max_depth)) continue;
      const std::size_t i = static_cast<std::size_t>(v) * opt.width + u;
      f.depth[i] = static_cast<float>(t);
      f.label[i] = static_cast<std::int8_t>(cls);
    }
  return f;
}

SemanticCloud to_semantic_cloud(const DepthFrame& f, const SemanticCloudOptions& opt) {
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    std::array<int, 32> votes{};
    std::size_t order = 0;
  };
  std::unordered_map<std::uint64_t, Cell> cells;
  cells.reserve(f.depth.size() / 4);
  const double inv = 1.0 / opt.voxel;
  const auto& c = f.camera;
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * f.width + u;
      const double z = f.depth[i];
      if (z <= 0) continue;
      const Eigen::Vector3d p((u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z);
      const auto q = [&](double x) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x * inv)) + (1 << 20)) & 0x1fffff;
      };
      const std::uint64_t key = q(p.x()) | q(p.y()) << 21 | q(p.z()) << 42;
      auto [it, fresh] = cells.try_emplace(key);
      if (fresh) it->second.order = cells.size();
      it->second.sum += p;
      ++it->second.n;
      if (f.label[i] >= 0 && f.label[i] < 32) ++it->second.votes[f.label[i]];
    }
  // Deterministic output order (first-seen pixel order), independent of the hash map's iteration.
  std::vector<const Cell*> ordered;
  ordered.reserve(cells.size());
  for (const auto& [k, cell] : cells) ordered.push_back(&cell);
  std::sort(ordered.begin(), ordered.end(), [](const Cell* a, const Cell* b) { return a->order < b->order; });

  SemanticCloud cloud;
  cloud.num_classes = opt.num_classes;
  cloud.reserve(ordered.size());
  std::mt19937 rng(opt.seed);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  std::vector<float> row(opt.num_classes);
  for (const Cell* cell : ordered) {
    const int cls = static_cast<int>(std::max_element(cell->votes.begin(), cell->votes.end()) - cell->votes.begin());
    float rest = 0;
    for (int k = 0; k < opt.num_classes; ++k) rest += row[k] = k == cls ? 0.f : u01(rng);
    for (int k = 0; k < opt.num_classes; ++k) row[k] = k == cls ? opt.true_prob : (1.f - opt.true_prob) * row[k] / rest;
    cloud.push_back((cell->sum / cell->n).cast<float>(), row);
  }
  return cloud;
}

}  // namespace edgescene::sim
