// `edgescene bench map`: the semantic voxel map against its floor and OctoMap, on the same input, in one
// process. Input: one 848×480 depth frame of a furnished room generated in code (D455-like camera,
// 2.6 m high, looking down; 5 cm voxel filter; 16-class probabilities), and, when present, the real
// RGB-D sequences in shared/data/rgbd integrated with their poses.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "apps/bench_util.hpp"
#include "apps/command.hpp"
#include "apps/output.hpp"
#include "backend/map/hash_table_bench.hpp"
#include "backend/map/integrate.hpp"
#include "backend/map/occlusion_query.hpp"
#include "backend/map/ray_traversal.hpp"
#include "eval/datasets/rgbd_labels.hpp"
#include "eval/datasets/rgbd_sequence.hpp"
#include "sim/closed_loop.hpp"
#include "sim/hall_rig.hpp"
#include "sim/hall_scene.hpp"
#include "sim/room_depth.hpp"

namespace edgescene::apps {
namespace {

octomap::Pointcloud to_octomap(const SemanticCloud& c, const Eigen::Isometry3d& T) {
  octomap::Pointcloud pc;
  pc.reserve(c.size());
  for (const auto& p : c.points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d w = T * p.cast<double>();
    pc.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
  }
  return pc;
}

struct Posed {
  SemanticCloud cloud;
  Eigen::Isometry3d T;
};

// Voxels present in only one of two maps, and voxels present in both whose argmax class differs.
struct MapDifference {
  std::size_t only_a = 0, only_b = 0, argmax_differs = 0;
};
MapDifference compare_maps(const map::VoxelMap& a, const map::VoxelMap& b) {
  MapDifference d;
  for (map::VoxelMap::Slot s = 0; s < a.size(); ++s) {
    const map::VoxelMap::Slot t = b.find_key(a.key(s));
    if (t == map::VoxelMap::kNoSlot) ++d.only_a;
    else d.argmax_differs += a.best_class(s).cls != b.best_class(t).cls;
  }
  for (map::VoxelMap::Slot s = 0; s < b.size(); ++s) d.only_b += a.find_key(b.key(s)) == map::VoxelMap::kNoSlot;
  return d;
}

// Sequence timings: mean ms per frame over the sequence, median over `reps` fresh runs.
nlohmann::json bench_sequence(const std::string& name, const std::vector<Posed>& frames, int reps) {
  double points = 0;
  for (const auto& f : frames) points += static_cast<double>(f.cloud.size());
  map::VoxelMap fast_map, exact_map;
  enum class Mode { kDefault, kWalks, kExact, kPointsOnly };
  auto run_ours = [&](Mode mode, std::size_t* voxels, double* bpv, map::VoxelMap* keep) {
    std::vector<double> per;
    for (int r = 0; r < reps; ++r) {
      map::VoxelMap m;
      map::IntegrateOptions o;
      o.ray_cast = mode != Mode::kPointsOnly;
      if (mode == Mode::kWalks || mode == Mode::kExact) o.free_space.method = map::FreeSpaceOptions::Method::kWalks;
      o.free_space.shared_prefixes = mode != Mode::kExact;
      map::Integrator integ(o);
      const auto t0 = clock_type::now();
      for (const auto& f : frames) integ.integrate(m, f.cloud, f.T);
      per.push_back(ms_since(t0) / frames.size());
      if (voxels) *voxels = m.size();
      if (bpv) *bpv = m.bytes_per_voxel();
      if (keep) *keep = m;
    }
    return median(per);
  };
  auto run_octo = [&](bool discretize, std::size_t* nodes) {
    std::vector<octomap::Pointcloud> pcs;
    for (const auto& f : frames) pcs.push_back(to_octomap(f.cloud, f.T));
    std::vector<double> per;
    for (int r = 0; r < std::max(1, reps / 2); ++r) {
      octomap::OcTree tree(0.1);
      const auto t0 = clock_type::now();
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const Eigen::Vector3d o = frames[i].T.translation();
        tree.insertPointCloud(pcs[i], octomap::point3d(o.x(), o.y(), o.z()), -1, false, discretize);
      }
      per.push_back(ms_since(t0) / frames.size());
      if (nodes) *nodes = tree.size();
    }
    return median(per);
  };
  std::size_t voxels = 0, nodes = 0;
  double bpv = 0;
  nlohmann::json j;
  j["name"] = name;
  j["frames"] = frames.size();
  j["points_per_frame"] = points / std::max<std::size_t>(1, frames.size());
  j["ours_ms"] = run_ours(Mode::kDefault, &voxels, &bpv, &fast_map);
  j["ours_walks_ms"] = run_ours(Mode::kWalks, nullptr, nullptr, nullptr);
  j["ours_exact_ms"] = run_ours(Mode::kExact, nullptr, nullptr, &exact_map);
  j["points_only_ms"] = run_ours(Mode::kPointsOnly, nullptr, nullptr, nullptr);
  // The default's final map against the full traversal's: voxels present in only one of the two maps,
  // and voxels present in both whose argmax class differs.
  const MapDifference d = compare_maps(exact_map, fast_map);
  j["exact_vs_default"] = {{"voxels_exact", exact_map.size()}, {"voxels_default", fast_map.size()},
                           {"only_exact", d.only_a}, {"only_default", d.only_b}, {"argmax_differs", d.argmax_differs}};
  j["octomap_ms"] = run_octo(false, &nodes);
  j["octomap_discretize_ms"] = run_octo(true, nullptr);
  j["ratio_octomap"] = j["octomap_discretize_ms"].get<double>() / j["ours_ms"].get<double>();
  j["voxels"] = voxels;
  j["bytes_per_voxel"] = bpv;
  j["octomap_nodes"] = nodes;
  return j;
}

std::vector<Posed> load_sequence(const std::filesystem::path& dir) {
  const eval::RgbdSequence seq = eval::open_rgbd_sequence(dir);
  const Eigen::Vector3d up = eval::estimate_up(seq);
  const double floor_h = eval::estimate_floor_height(seq, up);
  std::vector<Posed> out;
  for (std::size_t i = 0; i < seq.depth_files.size(); ++i)
    out.push_back({eval::rgbd_semantic_cloud(eval::read_depth_image(seq.depth_files[i]), seq.intrinsics,
                                             seq.T_world_camera[i], up, floor_h),
                   seq.T_world_camera[i]});
  return out;
}

// Occlusion queries as the feedback builder asks them in the simulated hall: the prior map of the
// building plus the furniture's surfaces (5 cm samples), the 20 cameras of the hall rig, and for each
// camera the joints of a person standing at every point of a 1 m grid that the camera sees (COCO joint
// heights 0.08 … 1.66 m, ±0.2 m sideways). Times the walk with and without tile jumps, interleaved.
nlohmann::json bench_occlusion(int reps) {
  progress("bench map: occlusion queries in the hall", 0, 1);
  const sim::HallScene scene = sim::default_hall();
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
            pts.push_back((b.min + size.cwiseProduct(Eigen::Vector3d(double(i) / nx, double(k) / ny, double(l) / nz))).cast<float>());
  }
  for (const Eigen::Vector3f& p : pts) m.hit(m.find_or_insert(m.index_of(p.cast<double>())));
  const Rig rig = sim::make_hall_rig(scene);
  const double heights[kNumJoints] = {1.62, 1.66, 1.66, 1.6, 1.6, 1.42, 1.42, 1.12, 1.12, 0.85, 0.85, 0.95, 0.95, 0.5, 0.5, 0.08, 0.08};
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> queries;  // camera centre, joint
  for (const Camera& cam : rig.cameras)
    for (double x = 0.5; x < scene.size.x(); x += 1.0)
      for (double y = 0.5; y < scene.size.y(); y += 1.0)
        for (int j = 0; j < kNumJoints; ++j) {
          const Eigen::Vector3d X(x + (j % 2 ? 0.2 : -0.2), y, heights[j]);
          const Eigen::Vector3d Xc = cam.to_camera(X);
          if (Xc.z() > 0.1 && cam.in_image(cam.project_camera(Xc))) queries.emplace_back(cam.center(), X);
        }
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
  progress("bench map: occlusion queries in the hall", 1, 1);
  const double n = static_cast<double>(std::max<std::size_t>(1, queries.size()));
  return {{"queries", queries.size()},
          {"map_voxels", m.size()},
          {"occluded", occluded},
          {"flags_differ", differ},
          {"us_per_query", median(jump_ms) * 1e3 / n},
          {"us_per_query_no_jumps", median(plain_ms) * 1e3 / n},
          {"speedup", median(plain_ms) / std::max(1e-9, median(jump_ms))}};
}

void run_bench(int reps, const std::string& rgbd_root, bool json) {
  progress("bench map: render 848x480 room", 0, 1);
  const sim::RoomScene scene = sim::furnished_room();
  const Eigen::Isometry3d T = sim::d455_bench_pose();
  const sim::DepthFrame frame = sim::render_depth(scene, T);
  const SemanticCloud cloud = sim::to_semantic_cloud(frame);
  std::size_t raw = 0;
  for (float d : frame.depth) raw += d > 0;
  progress("bench map: render 848x480 room", 1, 1);
  auto min_of = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); };

  // Each method warms up on the frame once (the first frame builds the map), then the steady state on
  // the same frame. The methods run interleaved, one of each per round, so that a burst of load on a
  // shared machine hits them alike (the ratios are taken within the same rounds).
  map::VoxelMap m, mp, me, mw;
  map::Integrator integ;  // default: crossing tests (FreeSpaceOptions::Method::kAuto)
  map::IntegrateOptions eo, wo;
  eo.free_space.method = wo.free_space.method = map::FreeSpaceOptions::Method::kWalks;
  eo.free_space.shared_prefixes = false;  // full traversal of every ray (exact)
  map::Integrator integ_e(eo), integ_w(wo);  // walks with shared prefixes: the baseline the exact crossing tests are compared with
  integ_e.integrate(me, cloud, T);
  integ_w.integrate(mw, cloud, T);
  map::IntegrateOptions po;
  po.ray_cast = false;
  map::Integrator integ_p(po);
  const map::IntegrationStats first = integ.integrate(m, cloud, T);
  integ_p.integrate(mp, cloud, T);
  const std::vector<map::VoxelIndex> ends = map::unique_endpoints(cloud, T, m.resolution());
  const octomap::Pointcloud pc = to_octomap(cloud, T);
  const octomap::point3d origin(T.translation().x(), T.translation().y(), T.translation().z());
  octomap::OcTree tree(m.resolution()), tree_d(m.resolution());
  tree.insertPointCloud(pc, origin, -1, false, false);
  tree_d.insertPointCloud(pc, origin, -1, false, true);
  const int octo_every = 4;  // OctoMap is ~10× slower: time it every 4th round (at least 3 times)
  std::vector<double> ours, ours_exact, ours_walks, points_only, floor_t, octo, octo_d;
  map::IntegrationStats st, st_e, st_w;
  std::uint64_t sum = 0, check = 0;
  std::size_t visits = 0;
  for (int r = 0; r < reps; ++r) {
    auto t0 = clock_type::now();
    st = integ.integrate(m, cloud, T);
    ours.push_back(ms_since(t0));
    t0 = clock_type::now();
    st_e = integ_e.integrate(me, cloud, T);
    ours_exact.push_back(ms_since(t0));
    t0 = clock_type::now();
    st_w = integ_w.integrate(mw, cloud, T);
    ours_walks.push_back(ms_since(t0));
    t0 = clock_type::now();
    integ_p.integrate(mp, cloud, T);
    points_only.push_back(ms_since(t0));
    t0 = clock_type::now();
    visits = map::traverse_floor(T.translation(), m.resolution(), ends, &check);
    floor_t.push_back(ms_since(t0));
    sum += check;
    if (r % octo_every == 0 || reps - r <= 3 - static_cast<int>(octo.size())) {
      t0 = clock_type::now();
      tree.insertPointCloud(pc, origin, -1, false, false);
      octo.push_back(ms_since(t0));
      t0 = clock_type::now();
      tree_d.insertPointCloud(pc, origin, -1, false, true);
      octo_d.push_back(ms_since(t0));
    }
    progress("bench map: 848x480 frame, all methods", r + 1, reps);
  }
  const std::size_t octo_bytes = tree_d.memoryUsage(), octo_nodes = tree_d.size();
  // Hash tables on the map's own access pattern: stored keys, and every voxel the rays traverse.
  std::vector<map::VoxelKey> stored, probes;
  for (map::VoxelMap::Slot s = 0; s < m.size(); ++s) stored.push_back(m.key(s));
  const Eigen::Vector3d o = T.translation() / m.resolution();
  for (const auto& e : ends)
    map::traverse_voxels(o, e, [&](int x, int y, int z) {
      probes.push_back(map::pack_key(x, y, z));
      return true;
    });
  const auto hash = map::bench_hash_tables(stored, probes, std::max(3, reps / 4));
  progress("bench map: hash tables", 1, 1);

  nlohmann::json j;
  j["ours_ms"] = median(ours);
  j["ours_exact_ms"] = median(ours_exact);
  j["ratio_octomap_exact"] = median(octo_d) / median(ours_exact);
  j["ratio_floor_exact"] = median(ours_exact) / median(floor_t);
  j["ours_walks_ms"] = median(ours_walks);
  j["ratio_octomap_walks"] = median(octo_d) / median(ours_walks);
  j["ratio_floor_walks"] = median(ours_walks) / median(floor_t);
  j["points_only_ms"] = median(points_only);
  j["floor_ms"] = median(floor_t);
  j["octomap_ms"] = median(octo);
  j["octomap_discretize_ms"] = median(octo_d);
  j["ratio_octomap"] = median(octo_d) / median(ours);
  j["ratio_floor"] = median(ours) / median(floor_t);
  j["bytes_per_voxel"] = m.bytes_per_voxel();
  j["voxels"] = m.size();
  j["filter_bytes"] = m.filter_bytes();
  j["octomap_bytes"] = octo_bytes;
  j["octomap_nodes"] = octo_nodes;
  j["frame"] = {{"width", frame.width},   {"height", frame.height},        {"raw_points", raw},
                {"points", cloud.size()}, {"endpoints", st.endpoints},     {"visits", st_e.visits},
                {"floor_visits", visits}, {"probes", st_e.probes},         {"person_points", st.person_points},
                {"new_voxels_first_frame", first.new_voxels}};
  // The default's free space: crossing tests (per stored voxel not hit this frame) and their cost.
  const MapDifference d = compare_maps(me, m);
  j["crossings"] = {{"used", st.crossing_tests_used}, {"voxels_tested", st.probes}, {"ray_box_tests", st.visits},
                    {"voxels_exact", me.size()}, {"only_exact", d.only_a}, {"only_default", d.only_b},
                    {"argmax_differs", d.argmax_differs}};
  // The walks with shared prefixes against the full traversal (voxels walked inside non-empty blocks).
  const map::FreeSpaceComparison fc = map::compare_free_space(m, T.translation(), ends, wo.free_space);
  j["free_space"] = {{"max_consecutive", wo.free_space.max_consecutive}, {"exact_voxels", fc.exact},
                     {"shared_voxels", fc.approx}, {"missed", fc.missed}, {"extra", fc.extra},
                     {"missed_stored", fc.missed_stored}, {"exact_visits", st_e.visits}, {"exact_probes", st_e.probes},
                     {"shared_visits", st_w.visits}, {"shared_probes", st_w.probes}};
  j["reps"] = reps;
  j["octomap_reps"] = octo.size();
  j["min_ms"] = {{"ours", min_of(ours)}, {"ours_walks", min_of(ours_walks)}, {"ours_exact", min_of(ours_exact)},
                 {"points_only", min_of(points_only)}, {"floor", min_of(floor_t)},
                 {"octomap", min_of(octo)}, {"octomap_discretize", min_of(octo_d)}};
  j["record_bytes"] = sizeof(map::VoxelKey) + sizeof(map::VoxelState) + sizeof(map::VoxelGeometry) +
                      2 * static_cast<std::size_t>(m.num_classes()) + sizeof(std::pair<map::VoxelKey, std::uint32_t>) + 1;
  nlohmann::json hj = nlohmann::json::array();
  for (const auto& h : hash)
    hj.push_back({{"name", h.name}, {"insert_ms", h.insert_ms}, {"probe_ms", h.probe_ms}, {"hits", h.hits},
                  {"stored", stored.size()}, {"probes", probes.size()}});
  j["hash_tables"] = hj;
  j["machine"] = {{"cpu", cpu_model()}, {"threads", std::thread::hardware_concurrency()}};
  j["checksum"] = sum & 0xffff;
  j["occlusion"] = bench_occlusion(std::max(3, reps / 4));

  nlohmann::json ds = nlohmann::json::array();
  for (const char* name : {"icl-nuim-slambook", "kinect-slambook"}) {
    const std::filesystem::path dir = std::filesystem::path(rgbd_root) / name;
    if (!std::filesystem::exists(dir / "pose.txt")) {
      std::fprintf(stderr, "bench map: %s not found, skipped\n", dir.c_str());
      continue;
    }
    progress(std::string("bench map: ") + name, 0, 1);
    ds.push_back(bench_sequence(name, load_sequence(dir), std::max(3, reps / 4)));
    progress(std::string("bench map: ") + name, 1, 1);
  }
  j["datasets"] = ds;

  if (json) {
    print_json(j);
    return;
  }
  std::vector<std::vector<std::string>> rows = {
      {"ours (ray casting by crossing tests)", fmt(median(ours), 2), "1.00"},
      {"ours, walks with shared prefixes", fmt(median(ours_walks), 2), fmt(median(ours_walks) / median(ours), 2)},
      {"ours, walks, full traversal (exact)", fmt(median(ours_exact), 2), fmt(median(ours_exact) / median(ours), 2)},
      {"ours (points only)", fmt(median(points_only), 2), fmt(median(points_only) / median(ours), 2)},
      {"traversal floor (no map access)", fmt(median(floor_t), 2), fmt(median(floor_t) / median(ours), 2)},
      {"OctoMap insertPointCloud", fmt(median(octo), 2), fmt(median(octo) / median(ours), 2)},
      {"OctoMap insertPointCloud discretize", fmt(median(octo_d), 2), fmt(median(octo_d) / median(ours), 2)}};
  std::printf("848x480 room frame: %zu raw points, %zu after 5 cm filter, %zu endpoint voxels, %zu voxels walked "
              "(full traversal), %zu stored voxels crossing-tested (%zu ray-box tests); %zu voxels (%zu by the full "
              "traversal), %.1f B/voxel\n",
              raw, cloud.size(), st.endpoints, st_e.visits, st.probes, st.visits, m.size(), me.size(),
              m.bytes_per_voxel());
  print_table({"method", "ms/frame", "× ours"}, rows);
  std::printf("\n");
  std::vector<std::vector<std::string>> hrows;
  for (const auto& h : hash) hrows.push_back({h.name, fmt(h.insert_ms, 3), fmt(h.probe_ms, 3)});
  print_table({"hash table (map access pattern)", "insert ms", "probe ms"}, hrows);
  const nlohmann::json& oc = j["occlusion"];
  std::printf("\nocclusion queries in the hall (%zu queries, %zu voxels, %zu occluded, %zu flags differ)\n",
              oc["queries"].get<std::size_t>(), oc["map_voxels"].get<std::size_t>(), oc["occluded"].get<std::size_t>(),
              oc["flags_differ"].get<std::size_t>());
  print_table({"walk", "us/query", "speed-up"},
              {{"tile jumps (default)", fmt(oc["us_per_query"].get<double>(), 3), fmt(oc["speedup"].get<double>(), 2)},
               {"every voxel (traverse_voxels)", fmt(oc["us_per_query_no_jumps"].get<double>(), 3), "1.00"}});
  if (!ds.empty()) {
    std::printf("\n");
    std::vector<std::vector<std::string>> drows;
    for (const auto& d : ds)
      drows.push_back({d["name"], std::to_string(d["frames"].get<int>()), fmt(d["points_per_frame"].get<double>(), 0),
                       fmt(d["ours_ms"].get<double>(), 2), fmt(d["ours_walks_ms"].get<double>(), 2),
                       fmt(d["points_only_ms"].get<double>(), 2),
                       fmt(d["octomap_ms"].get<double>(), 2), fmt(d["octomap_discretize_ms"].get<double>(), 2),
                       std::to_string(d["voxels"].get<std::size_t>())});
    print_table({"sequence", "frames", "points/frame", "ours ms", "walks ms", "points-only ms", "octomap ms", "octomap disc. ms", "voxels"},
                drows);
  }
}

std::string default_rgbd_root() {
  if (const char* env = std::getenv("EDGESCENE_DATA"); env && *env) return std::string(env) + "/rgbd";
  return "../shared/data/rgbd";
}

const CommandRegistrar kRegistrar([](CLI::App& root) {
  CLI::App& bench = group(root, "bench", "side-by-side benchmarks");
  auto* cmd = bench.add_subcommand("map", "semantic voxel map vs traversal floor and OctoMap");
  auto json = std::make_shared<bool>(false);
  auto reps = std::make_shared<int>(20);
  auto rgbd = std::make_shared<std::string>(default_rgbd_root());
  cmd->add_flag("--json", *json, "one JSON object on stdout");
  cmd->add_option("--reps", *reps, "timed repetitions per method (median reported)")->check(CLI::Range(1, 1000));
  cmd->add_option("--rgbd", *rgbd, "folder with the RGB-D sequences (icl-nuim-slambook, kinect-slambook)");
  cmd->callback([=] { run_bench(*reps, *rgbd, *json); });
});

}  // namespace
}  // namespace edgescene::apps
