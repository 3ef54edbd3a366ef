// `edgescene rig import` (a data set's calibration → the project's YAML rig) and `edgescene rig show`.
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "apps/command.hpp"
#include "apps/output.hpp"
#include "core/rig_io.hpp"

namespace edgescene::apps {

namespace {

struct RigArgs {
  std::string format = "auto";
  std::string in, out;
  std::vector<std::string> panoptic_cameras;
  std::vector<std::string> panoptic_types{"hd"};
  std::vector<int> voxelpose_size;
  bool json = false;
};

void add_source_options(CLI::App& cmd, RigArgs& a) {
  cmd.add_option("--format", a.format, "Input format (default: detected from the extension and content)")
      ->check(CLI::IsMember({"auto", "yaml", "4da", "voxelpose", "pose2sim", "panoptic", "qualisys"}));
  cmd.add_option("--panoptic-cameras", a.panoptic_cameras,
                 "Panoptic: keep these cameras, in this order (e.g. 00_03,00_06,00_12,00_13,00_23)")
      ->delimiter(',');
  cmd.add_option("--panoptic-types", a.panoptic_types, "Panoptic: camera types to keep (hd, vga, kinect-color)")
      ->delimiter(',')
      ->default_str("hd");
  cmd.add_option("--voxelpose-size", a.voxelpose_size,
                 "VoxelPose: image size W,H (the file has none; default 1032,776)")
      ->delimiter(',')
      ->expected(2);
  cmd.add_flag("--json", a.json, "Print one JSON object on stdout");
}

struct Loaded {
  Rig rig;
  RigExtras extras;
  RigFormat format;
};

Loaded load(const RigArgs& a) {
  RigLoadOptions opt;
  opt.panoptic.names = a.panoptic_cameras;
  opt.panoptic.types = a.panoptic_types;
  if (!a.voxelpose_size.empty()) opt.voxelpose.image_size = {a.voxelpose_size[0], a.voxelpose_size[1]};
  Loaded l;
  l.format = a.format == "auto" ? detect_rig_format(a.in) : parse_rig_format(a.format);
  if (l.format == RigFormat::kYaml)
    l.rig = load_rig_yaml(a.in, &l.extras);
  else
    l.rig = load_rig(a.in, l.format, opt);
  return l;
}

nlohmann::json cameras_json(const Loaded& l) {
  nlohmann::json cams = nlohmann::json::array();
  for (const Camera& c : l.rig.cameras) {
    const Eigen::Vector3d C = c.center();
    const Distortion& d = c.distortion;
    nlohmann::json j = {{"id", c.id},
                        {"kind", c.kind == CameraKind::kRgbd ? "rgbd" : "rgb"},
                        {"image_size", {c.image_size.x(), c.image_size.y()}},
                        {"center", {C.x(), C.y(), C.z()}},
                        {"fx", c.K()(0, 0)},
                        {"fy", c.K()(1, 1)},
                        {"cx", c.K()(0, 2)},
                        {"cy", c.K()(1, 2)},
                        {"distortion", {d.k1, d.k2, d.p1, d.p2, d.k3}},
                        {"distorted", !d.is_zero()}};
    if (const auto it = l.extras.find(c.id); it != l.extras.end()) {
      if (it->second.depth) j["depth"] = true;
      if (it->second.thermal) j["thermal"] = true;
    }
    cams.push_back(j);
  }
  return cams;
}

void print_cameras(const Loaded& l) {
  std::vector<std::vector<std::string>> rows;
  for (const Camera& c : l.rig.cameras) {
    const Eigen::Vector3d C = c.center();
    std::string extras;
    if (const auto it = l.extras.find(c.id); it != l.extras.end())
      extras = std::string(it->second.depth ? "depth " : "") + (it->second.thermal ? "thermal" : "");
    rows.push_back({c.id, c.kind == CameraKind::kRgbd ? "rgbd" : "rgb",
                    std::to_string(c.image_size.x()) + "x" + std::to_string(c.image_size.y()), fmt(c.K()(0, 0), 1),
                    fmt(c.K()(1, 1), 1), fmt(C.x(), 3), fmt(C.y(), 3), fmt(C.z(), 3),
                    c.distortion.is_zero() ? "no" : "yes", extras.empty() ? "-" : extras});
  }
  print_table({"id", "kind", "size", "fx", "fy", "centre x (m)", "y", "z", "distortion", "extras"}, rows);
}

void run_show(const RigArgs& a) {
  const Loaded l = load(a);
  if (a.json) {
    print_json({{"file", a.in}, {"format", to_string(l.format)}, {"cameras", cameras_json(l)}});
    return;
  }
  std::fprintf(stderr, "%s: %zu cameras (%s)\n", a.in.c_str(), l.rig.size(), to_string(l.format).c_str());
  print_cameras(l);
}

void run_import(const RigArgs& a) {
  const Loaded l = load(a);
  save_rig_yaml(l.rig, a.out, l.extras);
  if (a.json) {
    print_json({{"in", a.in}, {"out", a.out}, {"format", to_string(l.format)}, {"cameras", cameras_json(l)}});
    return;
  }
  std::fprintf(stderr, "imported %zu cameras from %s (%s) into %s\n", l.rig.size(), a.in.c_str(),
               to_string(l.format).c_str(), a.out.c_str());
  print_cameras(l);
}

const CommandRegistrar registrar([](CLI::App& root) {
  CLI::App& rig = group(root, "rig", "Rig files: import a data set's calibration, show a rig");

  auto imp_args = std::make_shared<RigArgs>();
  CLI::App* imp = rig.add_subcommand("import",
                                     "Convert a calibration (4da, voxelpose, pose2sim, panoptic, qualisys, yaml) "
                                     "into the project's YAML rig (metres, z up, T_world_camera)");
  add_source_options(*imp, *imp_args);
  imp->add_option("--in", imp_args->in, "Calibration file")->required();
  imp->add_option("--out", imp_args->out, "Rig YAML to write")->required();
  imp->callback([imp_args] { run_import(*imp_args); });

  auto show_args = std::make_shared<RigArgs>();
  CLI::App* show = rig.add_subcommand("show", "Print the cameras of a rig or calibration file");
  add_source_options(*show, *show_args);
  show->add_option("file", show_args->in, "Rig or calibration file")->required();
  show->callback([show_args] { run_show(*show_args); });
});

}  // namespace

}  // namespace edgescene::apps
