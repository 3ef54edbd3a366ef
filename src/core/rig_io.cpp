// YAML rig files and the format-dispatching loader (format: docs/rig-format.md).
#include "core/rig_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/calibration_import_detail.hpp"

namespace edgescene {

namespace {

using calib_detail::fail;

std::string at_line(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

YAML::Node req(const YAML::Node& map, const std::string& k, const std::string& where) {
  if (!map.IsMap()) fail(where, "expected a mapping holding '" + k + "'" + at_line(map));
  const YAML::Node n = map[k];
  if (!n.IsDefined() || n.IsNull()) fail(where, "missing key '" + k + "'" + at_line(map));
  return n;
}

double number(const YAML::Node& n, const std::string& where, const std::string& name) {
  if (!n.IsScalar()) fail(where, name + " is not a number" + at_line(n));
  std::string s = n.Scalar();
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == ".nan" || lower == ".inf" || lower == "-.inf" || lower == "+.inf")
    fail(where, name + " is not a finite number ('" + s + "')" + at_line(n));
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec == std::errc::result_out_of_range) fail(where, name + " is out of range ('" + s + "')" + at_line(n));
  if (ec != std::errc() || ptr != e || b == e) fail(where, name + " is not a number ('" + s + "')" + at_line(n));
  if (!std::isfinite(v)) fail(where, name + " is not a finite number ('" + s + "')" + at_line(n));
  return v;
}

/// rows×cols, nested (list of rows) or flat row-major.
Eigen::MatrixXd matrix(const YAML::Node& n, int rows, int cols, const std::string& where, const std::string& name) {
  if (!n.IsSequence()) fail(where, name + " must be a list" + at_line(n));
  const std::string shape = std::to_string(rows) + "×" + std::to_string(cols);
  Eigen::MatrixXd M(rows, cols);
  if (n.size() > 0 && n[0].IsSequence()) {
    if (static_cast<int>(n.size()) != rows)
      fail(where, name + " must have " + std::to_string(rows) + " rows (" + shape + "), got " +
                      std::to_string(n.size()) + at_line(n));
    for (int r = 0; r < rows; ++r) {
      const YAML::Node row = n[r];
      if (!row.IsSequence() || static_cast<int>(row.size()) != cols)
        fail(where, name + " row " + std::to_string(r) + " must hold " + std::to_string(cols) + " numbers (" + shape +
                        ")" + at_line(row));
      for (int c = 0; c < cols; ++c)
        M(r, c) = number(row[c], where, name + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
    return M;
  }
  if (static_cast<int>(n.size()) != rows * cols)
    fail(where, name + " must hold " + std::to_string(rows * cols) + " numbers (" + shape + "), got " +
                    std::to_string(n.size()) + at_line(n));
  for (int i = 0; i < rows * cols; ++i)
    M(i / cols, i % cols) = number(n[i], where, name + "[" + std::to_string(i) + "]");
  return M;
}

Eigen::Vector2i size_of(const YAML::Node& n, const std::string& where, const std::string& name) {
  if (!n.IsSequence() || n.size() != 2) fail(where, name + " must be [W, H]" + at_line(n));
  return calib_detail::image_size(number(n[0], where, name + " width"), number(n[1], where, name + " height"), where,
                                  name);
}

Distortion distortion_of(const YAML::Node& n, const std::string& where) {
  if (!n.IsSequence() || (n.size() != 4 && n.size() != 5))
    fail(where, "distortion must hold 5 numbers [k1, k2, p1, p2, k3] (or 4, k3 = 0)" + at_line(n));
  double d[5] = {0, 0, 0, 0, 0};
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (std::size_t i = 0; i < n.size(); ++i) d[i] = number(n[i], where, std::string("distortion ") + names[i]);
  return {d[0], d[1], d[2], d[3], d[4]};
}

SensorBlock block_of(const YAML::Node& n, const std::string& block, const std::string& where) {
  const std::string w = where + ": " + block;
  if (!n.IsMap()) fail(w, "must be a mapping" + at_line(n));
  SensorBlock b;
  b.image_size = size_of(req(n, "image_size", w), w, "image_size");
  b.K = matrix(req(n, "K", w), 3, 3, w, "K");
  calib_detail::check_K(b.K, w);
  if (const YAML::Node d = n["distortion"]; d.IsDefined() && !d.IsNull()) b.distortion = distortion_of(d, w);
  const std::string tkey = "T_camera_" + block;
  b.T_camera_sensor = calib_detail::rigid_transform(matrix(req(n, tkey, w), 4, 4, w, tkey), w, tkey);
  return b;
}

// ---- writing -------------------------------------------------------------------------------------

/// Shortest text that reads back as the same double.
std::string exact(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ptr);
}

void emit_matrix(YAML::Emitter& out, const Eigen::MatrixXd& M) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < M.rows(); ++r) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int c = 0; c < M.cols(); ++c) out << exact(M(r, c));
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void emit_size(YAML::Emitter& out, const Eigen::Vector2i& s) {
  out << YAML::Flow << YAML::BeginSeq << s.x() << s.y() << YAML::EndSeq;
}

void emit_distortion(YAML::Emitter& out, const Distortion& d) {
  out << YAML::Flow << YAML::BeginSeq << exact(d.k1) << exact(d.k2) << exact(d.p1) << exact(d.p2) << exact(d.k3)
      << YAML::EndSeq;
}

void emit_block(YAML::Emitter& out, const std::string& name, const SensorBlock& b) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "image_size" << YAML::Value;
  emit_size(out, b.image_size);
  out << YAML::Key << "K" << YAML::Value;
  emit_matrix(out, b.K);
  out << YAML::Key << "distortion" << YAML::Value;
  emit_distortion(out, b.distortion);
  out << YAML::Key << ("T_camera_" + name) << YAML::Value;
  emit_matrix(out, b.T_camera_sensor.matrix());
  out << YAML::EndMap;
}

RigFormat detect_json(const std::filesystem::path& path, const std::string& text) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(path.string(), std::string("invalid JSON: ") + e.what());
  }
  if (doc.is_object() && doc.contains("cameras") && doc["cameras"].is_array()) return RigFormat::kPanoptic;
  if (doc.is_object() && !doc.empty() && doc.begin()->is_object()) {
    const auto& cam = *doc.begin();
    if (cam.contains("RT")) return RigFormat::k4da;
    if (cam.contains("R") && cam.contains("T")) return RigFormat::kVoxelPose;
  }
  fail(path.string(),
       "unrecognised JSON calibration (expected 4D Association {id: {K, RT, imgSize}}, "
       "VoxelPose {id: {R, T, fx, …}} or Panoptic {cameras: […]})");
}

}  // namespace

Rig parse_rig_yaml(const std::string& text, const std::string& source, RigExtras* extras) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source, "invalid YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!doc.IsMap()) fail(source, "expected a mapping with a 'cameras' list at the top level");
  const YAML::Node cams = req(doc, "cameras", source);
  if (!cams.IsSequence()) fail(source, "'cameras' must be a list" + at_line(cams));
  Rig rig;
  RigExtras found;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const YAML::Node c = cams[i];
    const std::string entry = source + ": cameras[" + std::to_string(i) + "]";
    const YAML::Node idn = req(c, "id", entry);
    if (!idn.IsScalar()) fail(entry, "id must be a string" + at_line(idn));
    const std::string id = idn.Scalar();
    const std::string where = source + ": camera '" + id + "'";
    const std::string kind = req(c, "kind", where).IsScalar() ? c["kind"].Scalar() : "";
    if (kind != "rgbd" && kind != "rgb")
      fail(where, "kind must be 'rgbd' or 'rgb', got '" + kind + "'" + at_line(c["kind"]));
    const Eigen::Vector2i size = size_of(req(c, "image_size", where), where, "image_size");
    const Eigen::Matrix3d K = matrix(req(c, "K", where), 3, 3, where, "K");
    Distortion dist;
    if (const YAML::Node d = c["distortion"]; d.IsDefined() && !d.IsNull()) dist = distortion_of(d, where);
    const Eigen::Isometry3d T = calib_detail::rigid_transform(
        matrix(req(c, "T_world_camera", where), 4, 4, where, "T_world_camera"), where, "T_world_camera");
    calib_detail::check_K(K, where);
    calib_detail::check_distortion(dist, where);
    rig.cameras.emplace_back(id, kind == "rgbd" ? CameraKind::kRgbd : CameraKind::kRgb, size, K, dist, T);
    SensorExtras ex;
    if (const YAML::Node b = c["depth"]; b.IsDefined() && !b.IsNull()) ex.depth = block_of(b, "depth", where);
    if (const YAML::Node b = c["thermal"]; b.IsDefined() && !b.IsNull()) ex.thermal = block_of(b, "thermal", where);
    if (ex.depth || ex.thermal) found[id] = ex;
  }
  calib_detail::check_rig_ids(rig, source);
  if (extras) *extras = std::move(found);
  return rig;
}

Rig load_rig_yaml(const std::filesystem::path& path, RigExtras* extras) {
  return parse_rig_yaml(calib_detail::read_file(path), path.string(), extras);
}

std::string rig_to_yaml(const Rig& rig, const RigExtras& extras) {
  YAML::Emitter out;
  out << YAML::Comment(
      "edgescene rig: T_world_camera maps camera -> world (metres, z up); K in pixels; "
      "distortion k1 k2 p1 p2 k3 (OpenCV)");
  out << YAML::BeginMap << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const Camera& c : rig.cameras) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << YAML::DoubleQuoted << c.id;
    out << YAML::Key << "kind" << YAML::Value << (c.kind == CameraKind::kRgbd ? "rgbd" : "rgb");
    out << YAML::Key << "image_size" << YAML::Value;
    emit_size(out, c.image_size);
    out << YAML::Key << "K" << YAML::Value;
    emit_matrix(out, c.K());
    out << YAML::Key << "distortion" << YAML::Value;
    emit_distortion(out, c.distortion);
    out << YAML::Key << "T_world_camera" << YAML::Value;
    emit_matrix(out, c.T_world_camera().matrix());
    if (const auto it = extras.find(c.id); it != extras.end()) {
      if (it->second.depth) emit_block(out, "depth", *it->second.depth);
      if (it->second.thermal) emit_block(out, "thermal", *it->second.thermal);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("rig_to_yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void save_rig_yaml(const Rig& rig, const std::filesystem::path& path, const RigExtras& extras) {
  validate_rig(rig, path.string());
  const std::string text = rig_to_yaml(rig, extras);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) fail(path.string(), "cannot open for writing");
  f << text;
  if (!f.flush()) fail(path.string(), "write failed");
}

RigFormat parse_rig_format(const std::string& name) {
  if (name == "yaml") return RigFormat::kYaml;
  if (name == "4da") return RigFormat::k4da;
  if (name == "voxelpose") return RigFormat::kVoxelPose;
  if (name == "pose2sim") return RigFormat::kPose2Sim;
  if (name == "panoptic") return RigFormat::kPanoptic;
  if (name == "qualisys") return RigFormat::kQualisys;
  throw std::runtime_error("unknown rig format '" + name +
                           "' (expected yaml, 4da, voxelpose, pose2sim, panoptic or qualisys)");
}

std::string to_string(RigFormat format) {
  switch (format) {
    case RigFormat::kYaml:
      return "yaml";
    case RigFormat::k4da:
      return "4da";
    case RigFormat::kVoxelPose:
      return "voxelpose";
    case RigFormat::kPose2Sim:
      return "pose2sim";
    case RigFormat::kPanoptic:
      return "panoptic";
    case RigFormat::kQualisys:
      return "qualisys";
  }
  return "?";
}

RigFormat detect_rig_format(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".yaml" || ext == ".yml") return RigFormat::kYaml;
  if (ext == ".toml") return RigFormat::kPose2Sim;
  const std::string text = calib_detail::read_file(path);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (ext == ".json" || (first != std::string::npos && text[first] == '{')) return detect_json(path, text);
  // Qualisys .qca.txt: XML whose root element is <calibration>.
  if (first != std::string::npos && text[first] == '<' && text.find("<calibration", first) != std::string::npos)
    return RigFormat::kQualisys;
  // No telling extension: a TOML file starts its cameras with a [section] line.
  if (first != std::string::npos && text[first] == '[' && text.find("cameras:") == std::string::npos)
    return RigFormat::kPose2Sim;
  return RigFormat::kYaml;
}

Rig load_rig(const std::filesystem::path& path, RigFormat format, const RigLoadOptions& options) {
  switch (format) {
    case RigFormat::kYaml:
      return load_rig_yaml(path);
    case RigFormat::k4da:
      return import_4da(path);
    case RigFormat::kVoxelPose:
      return import_voxelpose(path, options.voxelpose);
    case RigFormat::kPose2Sim:
      return import_pose2sim(path);
    case RigFormat::kPanoptic:
      return import_panoptic(path, options.panoptic);
    case RigFormat::kQualisys:
      return import_qualisys(path, options.qualisys);
  }
  throw std::runtime_error("load_rig: bad format");
}

Rig load_rig(const std::filesystem::path& path, const RigLoadOptions& options) {
  return load_rig(path, detect_rig_format(path), options);
}

void validate_rig(const Rig& rig, const std::string& source) {
  calib_detail::check_rig_ids(rig, source);
  for (const Camera& c : rig.cameras) {
    const std::string where = source + ": camera '" + c.id + "'";
    if (c.id.empty()) fail(source, "empty camera id");
    calib_detail::check_image_size(c.image_size, where);
    calib_detail::check_K(c.K(), where);
    calib_detail::check_distortion(c.distortion, where);
    calib_detail::rigid_transform(c.T_world_camera().matrix(), where, "T_world_camera");
  }
}

}  // namespace edgescene
