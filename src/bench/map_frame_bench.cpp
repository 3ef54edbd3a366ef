#include "bench/map_frame_bench.hpp"

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "backend/map/integrate.hpp"
#include "backend/map/ray_traversal.hpp"
#include "bench/hash_table_bench.hpp"
#include "bench/map_difference.hpp"
#include "bench/octomap_baseline.hpp"
#include "bench/traverse_floor.hpp"
#include "core/order_statistics.hpp"
#include "sim/room_depth.hpp"

namespace edgescene::bench {

namespace {

struct RoomFrame {
  sim::DepthFrame depth;
  SemanticCloud cloud;
  Eigen::Isometry3d T;
  std::size_t raw_points = 0;  ///< pixels with depth
};

RoomFrame render_room_frame() {
  RoomFrame f;
  f.T = sim::d455_bench_pose();
  f.depth = sim::render_depth(sim::furnished_room(), f.T);
  f.cloud = sim::to_semantic_cloud(f.depth);
  for (float d : f.depth.depth) f.raw_points += d > 0;
  return f;
}

// Every method's map, integrator and timings on the frame. Default: crossing tests
// (FreeSpaceOptions::Method::kAuto); exact: walks, full traversal of every ray; walks: walks with shared
// prefixes (the baseline the exact crossing tests are compared with); points only: no ray casting.
struct FrameMethods {
  explicit FrameMethods(const RoomFrame& f) : frame(f), tree(m.resolution()), tree_d(m.resolution()) {
    exact_options.free_space.method = walks_options.free_space.method = map::FreeSpaceOptions::Method::kWalks;
    exact_options.free_space.shared_prefixes = false;
    points_options.ray_cast = false;
    integ_e = map::Integrator(exact_options);
    integ_w = map::Integrator(walks_options);
    integ_p = map::Integrator(points_options);
  }
  const RoomFrame& frame;
  map::VoxelMap m, mp, me, mw;
  map::IntegrateOptions exact_options, walks_options, points_options;
  map::Integrator integ, integ_e, integ_w, integ_p;
  map::IntegrationStats first, st, st_e, st_w;
  std::vector<map::VoxelIndex> ends;
  OctoMapTree tree, tree_d;  // OctoMap plain and with discretize, at the map's resolution
  std::vector<double> ours, ours_exact, ours_walks, points_only, floor_t, octo, octo_d;
  std::uint64_t checksum_sum = 0;
  std::size_t floor_visits = 0;
};

void warm_up(FrameMethods& x, const OctoMapCloud& pc) {
  const RoomFrame& f = x.frame;
  x.integ_e.integrate(x.me, f.cloud, f.T);
  x.integ_w.integrate(x.mw, f.cloud, f.T);
  x.first = x.integ.integrate(x.m, f.cloud, f.T);
  x.integ_p.integrate(x.mp, f.cloud, f.T);
  x.ends = map::unique_endpoints(f.cloud, f.T, x.m.resolution());
  x.tree.insert(pc, false);
  x.tree_d.insert(pc, true);
}

// One of each method on the frame; OctoMap (~10× slower) only when `octomap`.
void time_round(FrameMethods& x, const OctoMapCloud& pc, bool octomap) {
  const RoomFrame& f = x.frame;
  auto t0 = clock_type::now();
  x.st = x.integ.integrate(x.m, f.cloud, f.T);
  x.ours.push_back(ms_since(t0));
  t0 = clock_type::now();
  x.st_e = x.integ_e.integrate(x.me, f.cloud, f.T);
  x.ours_exact.push_back(ms_since(t0));
  t0 = clock_type::now();
  x.st_w = x.integ_w.integrate(x.mw, f.cloud, f.T);
  x.ours_walks.push_back(ms_since(t0));
  t0 = clock_type::now();
  x.integ_p.integrate(x.mp, f.cloud, f.T);
  x.points_only.push_back(ms_since(t0));
  t0 = clock_type::now();
  std::uint64_t check = 0;
  x.floor_visits = traverse_floor(f.T.translation(), x.m.resolution(), x.ends, &check);
  x.floor_t.push_back(ms_since(t0));
  x.checksum_sum += check;
  if (!octomap) return;
  t0 = clock_type::now();
  x.tree.insert(pc, false);
  x.octo.push_back(ms_since(t0));
  t0 = clock_type::now();
  x.tree_d.insert(pc, true);
  x.octo_d.push_back(ms_since(t0));
}

// Hash tables on the map's own access pattern: its stored keys, and every voxel the rays traverse.
nlohmann::json hash_tables_json(const FrameMethods& x, int reps) {
  std::vector<map::VoxelKey> stored, probes;
  for (map::VoxelMap::Slot s = 0; s < x.m.size(); ++s) stored.push_back(x.m.key(s));
  const Eigen::Vector3d o = x.frame.T.translation() / x.m.resolution();
  for (const auto& e : x.ends)
    map::traverse_voxels(o, e, [&](int vx, int vy, int vz) {
      probes.push_back(map::pack_key(vx, vy, vz));
      return true;
    });
  nlohmann::json hj = nlohmann::json::array();
  for (const auto& h : bench_hash_tables(stored, probes, reps))
    hj.push_back({{"name", h.name},
                  {"insert_ms", h.insert_ms},
                  {"probe_ms", h.probe_ms},
                  {"hits", h.hits},
                  {"stored", stored.size()},
                  {"probes", probes.size()}});
  return hj;
}

// Medians, minima and ratios of the timings.
void add_timings(nlohmann::json& j, const FrameMethods& x) {
  auto min_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); };
  const double ours = median(x.ours), exact = median(x.ours_exact), walks = median(x.ours_walks);
  const double floor = median(x.floor_t), octo_d = median(x.octo_d);
  j["ours_ms"] = ours;
  j["ours_exact_ms"] = exact;
  j["ours_walks_ms"] = walks;
  j["points_only_ms"] = median(x.points_only);
  j["floor_ms"] = floor;
  j["octomap_ms"] = median(x.octo);
  j["octomap_discretize_ms"] = octo_d;
  j["ratio_octomap"] = octo_d / ours;
  j["ratio_floor"] = ours / floor;
  j["ratio_octomap_exact"] = octo_d / exact;
  j["ratio_floor_exact"] = exact / floor;
  j["ratio_octomap_walks"] = octo_d / walks;
  j["ratio_floor_walks"] = walks / floor;
  j["min_ms"] = {{"ours", min_of(x.ours)},
                 {"ours_walks", min_of(x.ours_walks)},
                 {"ours_exact", min_of(x.ours_exact)},
                 {"points_only", min_of(x.points_only)},
                 {"floor", min_of(x.floor_t)},
                 {"octomap", min_of(x.octo)},
                 {"octomap_discretize", min_of(x.octo_d)}};
}

// The frame's deterministic counts: points, voxels, visits, and how the free-space modes differ.
void add_counts(nlohmann::json& j, const FrameMethods& x) {
  const RoomFrame& f = x.frame;
  j["bytes_per_voxel"] = x.m.bytes_per_voxel();
  j["voxels"] = x.m.size();
  j["filter_bytes"] = x.m.filter_bytes();
  j["octomap_bytes"] = x.tree_d.memory_bytes();
  j["octomap_nodes"] = x.tree_d.nodes();
  j["frame"] = {{"width", f.depth.width},
                {"height", f.depth.height},
                {"raw_points", f.raw_points},
                {"points", f.cloud.size()},
                {"endpoints", x.st.endpoints},
                {"visits", x.st_e.visits},
                {"floor_visits", x.floor_visits},
                {"probes", x.st_e.probes},
                {"person_points", x.st.person_points},
                {"new_voxels_first_frame", x.first.new_voxels}};
  // The default's free space: crossing tests (per stored voxel not hit this frame) and their cost.
  const MapDifference d = compare_maps(x.me, x.m);
  j["crossings"] = {{"used", x.st.crossing_tests_used},  {"voxels_tested", x.st.probes}, {"ray_box_tests", x.st.visits},
                    {"voxels_exact", x.me.size()},       {"only_exact", d.only_a},       {"only_default", d.only_b},
                    {"argmax_differs", d.argmax_differs}};
  // The walks with shared prefixes against the full traversal (voxels walked inside non-empty blocks).
  const map::FreeSpaceOptions& wf = x.walks_options.free_space;
  const map::FreeSpaceComparison fc = map::compare_free_space(x.m, f.T.translation(), x.ends, wf);
  j["free_space"] = {{"max_consecutive", wf.max_consecutive},
                     {"exact_voxels", fc.exact},
                     {"shared_voxels", fc.approx},
                     {"missed", fc.missed},
                     {"extra", fc.extra},
                     {"missed_stored", fc.missed_stored},
                     {"exact_visits", x.st_e.visits},
                     {"exact_probes", x.st_e.probes},
                     {"shared_visits", x.st_w.visits},
                     {"shared_probes", x.st_w.probes}};
  j["record_bytes"] = sizeof(map::VoxelKey) + sizeof(map::VoxelState) + sizeof(map::VoxelGeometry) +
                      2 * static_cast<std::size_t>(x.m.num_classes()) +
                      sizeof(std::pair<map::VoxelKey, std::uint32_t>) + 1;
  j["checksum"] = x.checksum_sum & 0xffff;
}

}  // namespace

nlohmann::json bench_map_frame(int reps, const Progress& progress) {
  report(progress, "bench map: render 848x480 room", 0, 1);
  const RoomFrame f = render_room_frame();
  report(progress, "bench map: render 848x480 room", 1, 1);
  FrameMethods x(f);
  const OctoMapCloud pc(f.cloud, f.T);
  warm_up(x, pc);
  const int octo_every = 4;
  for (int r = 0; r < reps; ++r) {
    time_round(x, pc, r % octo_every == 0 || reps - r <= 3 - static_cast<int>(x.octo.size()));
    report(progress, "bench map: 848x480 frame, all methods", r + 1, reps);
  }
  nlohmann::json j;
  add_timings(j, x);
  add_counts(j, x);
  j["hash_tables"] = hash_tables_json(x, std::max(3, reps / 4));
  report(progress, "bench map: hash tables", 1, 1);
  j["reps"] = reps;
  j["octomap_reps"] = x.octo.size();
  return j;
}

}  // namespace edgescene::bench
