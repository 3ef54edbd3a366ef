#include "bench/occlusion_bench.hpp"

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "backend/map/occlusion_query.hpp"
#include "core/order_statistics.hpp"
#include "sim/closed_loop.hpp"  // make_prior_map
#include "sim/hall_rig.hpp"
#include "sim/hall_scene.hpp"

namespace edgescene::bench {

namespace {

// The hall's prior map with 5 cm samples of every furniture box's surface marked occupied.
map::VoxelMap hall_map(const sim::HallScene& scene) {
  map::VoxelMap m = sim::make_prior_map(scene);
  std::vector<Eigen::Vector3f> pts;
  for (const sim::Box& b : scene.boxes_at(0)) {
    const Eigen::Vector3d size = b.max - b.min;
    const int nx = std::max(1, static_cast<int>(size.x() / 0.05)), ny = std::max(1, static_cast<int>(size.y() / 0.05)),
              nz = std::max(1, static_cast<int>(size.z() / 0.05));
    for (int i = 0; i <= nx; ++i)
      for (int k = 0; k <= ny; ++k)
        for (int l = 0; l <= nz; ++l)
          if (i == 0 || i == nx || k == 0 || k == ny || l == 0 || l == nz)
            pts.push_back((b.min + size.cwiseProduct(Eigen::Vector3d(double(i) / nx, double(k) / ny, double(l) / nz)))
                              .cast<float>());
  }
  for (const Eigen::Vector3f& p : pts) m.hit(m.find_or_insert(m.index_of(p.cast<double>())));
  return m;
}

// (camera centre, joint) for every joint of a person on the 1 m grid that the camera sees.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> hall_queries(const sim::HallScene& scene, const Rig& rig) {
  const double heights[kNumJoints] = {1.62, 1.66, 1.66, 1.6,  1.6, 1.42, 1.42, 1.12, 1.12,
                                      0.85, 0.85, 0.95, 0.95, 0.5, 0.5,  0.08, 0.08};
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> queries;
  for (const Camera& cam : rig.cameras)
    for (double x = 0.5; x < scene.size.x(); x += 1.0)
      for (double y = 0.5; y < scene.size.y(); y += 1.0)
        for (int j = 0; j < kNumJoints; ++j) {
          const Eigen::Vector3d X(x + (j % 2 ? 0.2 : -0.2), y, heights[j]);
          const Eigen::Vector3d Xc = cam.to_camera(X);
          if (Xc.z() > 0.1 && cam.in_image(cam.project_camera(Xc))) queries.emplace_back(cam.center(), X);
        }
  return queries;
}

}  // namespace

nlohmann::json bench_occlusion(int reps, const Progress& progress) {
  report(progress, "bench map: occlusion queries in the hall", 0, 1);
  const sim::HallScene scene = sim::default_hall();
  const map::VoxelMap m = hall_map(scene);
  const auto queries = hall_queries(scene, sim::make_hall_rig(scene));
  map::OcclusionOptions plain;
  plain.jump_tiles = false;
  std::vector<double> jump_ms, plain_ms;
  std::size_t occluded = 0, differ = 0;
  for (int r = 0; r < reps; ++r) {
    std::vector<std::uint8_t> a, b;
    a.reserve(queries.size()), b.reserve(queries.size());
    auto t0 = clock_type::now();
    for (const auto& [c, X] : queries) a.push_back(map::occluded(m, c, X));
    jump_ms.push_back(ms_since(t0));
    t0 = clock_type::now();
    for (const auto& [c, X] : queries) b.push_back(map::occluded(m, c, X, plain));
    plain_ms.push_back(ms_since(t0));
    occluded = static_cast<std::size_t>(std::count(a.begin(), a.end(), 1));
    differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  }
  report(progress, "bench map: occlusion queries in the hall", 1, 1);
  const double n = static_cast<double>(std::max<std::size_t>(1, queries.size()));
  return {{"queries", queries.size()},
          {"map_voxels", m.size()},
          {"occluded", occluded},
          {"flags_differ", differ},
          {"us_per_query", median(jump_ms) * 1e3 / n},
          {"us_per_query_no_jumps", median(plain_ms) * 1e3 / n},
          {"speedup", median(plain_ms) / std::max(1e-9, median(jump_ms))}};
}

}  // namespace edgescene::bench
