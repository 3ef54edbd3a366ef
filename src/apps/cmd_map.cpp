// `edgescene map build`: a semantic voxel map from a posed RGB-D sequence (the slambook layout, docs/evaluation.md),
// optionally on top of a prior map, exported as a class-coloured PLY and optionally as a snapshot.
//
// No segmentation network is shipped (docs/reference/peers.md §2), so points are labelled geometrically: floor from
// height and surface normal, everything else "other" with low confidence (eval/datasets/rgbd_labels.hpp).
#include <chrono>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/output.hpp"
#include "backend/map/integrate.hpp"
#include "backend/map/map_output.hpp"
#include "backend/map/prior_map.hpp"
#include "backend/map/snapshot.hpp"
#include "eval/datasets/pointcloud_io.hpp"
#include "eval/datasets/rgbd_labels.hpp"
#include "eval/datasets/rgbd_sequence.hpp"

namespace edgescene::apps {
namespace {

struct BuildArgs {
  std::string rgbd, prior, out, snapshot;
  double resolution = 0.10;
  bool json = false;
};

void build(const BuildArgs& a) {
  if (a.rgbd.empty()) throw std::runtime_error("map build: --rgbd DIR is required");
  if (a.out.empty()) throw std::runtime_error("map build: --out FILE.ply is required");
  // The prior first: a bad file fails before the sequence is read.
  const std::optional<eval::PointCloudData> prior =
      a.prior.empty() ? std::nullopt : std::optional<eval::PointCloudData>(eval::read_point_cloud(a.prior));
  const eval::RgbdSequence seq = eval::open_rgbd_sequence(a.rgbd);
  const Eigen::Vector3d up = eval::estimate_up(seq);
  const double floor_h = eval::estimate_floor_height(seq, up);
  map::VoxelMapOptions mo;
  mo.resolution = a.resolution;
  map::VoxelMap m(mo);

  nlohmann::json j;
  if (prior) {
    const map::PriorLoadStats ps = map::add_prior(m, prior->points, prior->labels);
    j["prior"] = {{"file", a.prior},
                  {"points", ps.points},
                  {"voxels", ps.voxels},
                  {"labelled_points", ps.labelled_points},
                  {"skipped", ps.skipped}};
  }
  map::Integrator integ;
  std::size_t points = 0, nonfinite = 0, out_of_range = 0, freed = 0;
  double ms = 0;
  for (std::size_t i = 0; i < seq.depth_files.size(); ++i) {
    const SemanticCloud cloud = eval::rgbd_semantic_cloud(eval::read_depth_image(seq.depth_files[i]), seq.intrinsics,
                                                          seq.T_world_camera[i], up, floor_h);
    const auto t0 = std::chrono::steady_clock::now();
    const map::IntegrationStats st = integ.integrate(m, cloud, seq.T_world_camera[i]);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    points += st.points_fused;
    nonfinite += st.nonfinite;
    out_of_range += st.out_of_range;
    freed += st.freed;
    progress("map build: " + seq.name, static_cast<long>(i + 1), static_cast<long>(seq.depth_files.size()));
  }

  // Export what a client would see: occupied voxels at their point mean, coloured by argmax class.
  map::MapOutputOptions oo;
  const std::vector<map::OutputVoxel> vox = map::occupied_voxels(m, oo);
  eval::PointCloudData ply;
  std::map<std::string, std::size_t> per_class;
  for (const auto& v : vox) {
    ply.points.push_back(v.position);
    const semantic::Rgb c = semantic::class_color(v.cls);
    ply.colors.push_back({c.r, c.g, c.b});
    ply.labels.push_back(v.cls);
    ply.probs.push_back(v.prob);
    ++per_class[semantic::class_name(v.cls)];
  }
  eval::write_ply(a.out, ply);
  if (!a.snapshot.empty()) map::save_snapshot(m, a.snapshot);

  j["sequence"] = seq.name;
  j["frames"] = seq.depth_files.size();
  j["points"] = points;
  j["nonfinite"] = nonfinite;
  j["out_of_range"] = out_of_range;
  j["freed"] = freed;
  j["voxels"] = m.size();
  j["exported"] = vox.size();
  j["classes"] = per_class;
  j["ms_per_frame"] = ms / static_cast<double>(seq.depth_files.size());
  j["bytes_per_voxel"] = m.bytes_per_voxel();
  j["up"] = {up.x(), up.y(), up.z()};
  j["floor_height"] = floor_h;
  j["labelling"] = "geometric: floor from height and normal, else other (no segmentation CNN yet)";
  j["out"] = a.out;
  if (!a.snapshot.empty()) j["snapshot"] = a.snapshot;
  if (a.json) {
    print_json(j);
    return;
  }
  std::printf("%s: %zu frames, %zu points fused, %zu voxels (%zu exported to %s), %.2f ms/frame\n", seq.name.c_str(),
              seq.depth_files.size(), points, m.size(), vox.size(), a.out.c_str(), j["ms_per_frame"].get<double>());
  std::vector<std::vector<std::string>> rows;
  for (const auto& [name, n] : per_class) rows.push_back({name, std::to_string(n)});
  print_table({"class", "voxels"}, rows);
  std::printf("labels are geometric (floor by height and normal, else other): no segmentation CNN yet\n");
}

const CommandRegistrar kRegistrar([](CLI::App& root) {
  CLI::App& grp = group(root, "map", "the allocentric semantic voxel map");
  auto* cmd = grp.add_subcommand("build", "build a semantic map from a posed RGB-D sequence and export it as PLY");
  auto a = std::make_shared<BuildArgs>();
  cmd->add_option("--rgbd", a->rgbd,
                  "RGB-D folder: depth/<i>.png|pgm + pose.txt (the slambook layout, docs/evaluation.md)")
      ->required();
  cmd->add_option("--prior", a->prior, "prior map (.ply or .pcd, world frame, optional label field)");
  cmd->add_option("--out", a->out, "output PLY: occupied voxels coloured by class")->required();
  cmd->add_option("--snapshot", a->snapshot, "also save the whole map as a checksummed snapshot");
  cmd->add_option("--resolution", a->resolution, "voxel size in metres (default 0.10, paper §3.3)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", a->json, "one JSON object on stdout");
  cmd->callback([a] { build(*a); });
});

}  // namespace
}  // namespace edgescene::apps
