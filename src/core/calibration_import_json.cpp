// JSON calibration readers: 4D Association, VoxelPose, CMU Panoptic (conventions: docs/rig-format.md).
#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/calibration_import.hpp"
#include "core/calibration_import_detail.hpp"

namespace edgescene {

namespace {

using Json = nlohmann::ordered_json;  // keeps the file's camera order
using calib_detail::fail;

Json parse_json(const std::filesystem::path& path) {
  const std::string text = calib_detail::read_file(path);
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for 1e999
    fail(path.string(), std::string("invalid JSON: ") + e.what());
  }
}

const Json& key(const Json& obj, const std::string& k, const std::string& where) {
  if (!obj.is_object()) fail(where, "expected an object holding '" + k + "', got " + obj.type_name());
  const auto it = obj.find(k);
  if (it == obj.end()) fail(where, "missing key '" + k + "'");
  return *it;
}

double number(const Json& j, const std::string& where, const std::string& name) {
  if (!j.is_number()) fail(where, name + " is not a number (got " + std::string(j.type_name()) + " " + j.dump() + ")");
  const double v = j.get<double>();
  calib_detail::check_finite(v, where, name);
  return v;
}

std::string text(const Json& j, const std::string& where, const std::string& name) {
  if (!j.is_string()) fail(where, name + " is not a string (got " + std::string(j.type_name()) + ")");
  return j.get<std::string>();
}

/// A rows×cols matrix given flat (row-major) or as a list of rows (a row may be [x] for a column).
Eigen::MatrixXd matrix(const Json& j, int rows, int cols, const std::string& where, const std::string& name) {
  if (!j.is_array()) fail(where, name + " must be a list of numbers, got " + std::string(j.type_name()));
  Eigen::MatrixXd M(rows, cols);
  const std::string shape = std::to_string(rows) + "×" + std::to_string(cols);
  if (!j.empty() && j.front().is_array()) {
    if (static_cast<int>(j.size()) != rows)
      fail(where,
           name + " must have " + std::to_string(rows) + " rows (" + shape + "), got " + std::to_string(j.size()));
    for (int r = 0; r < rows; ++r) {
      const Json& row = j[static_cast<std::size_t>(r)];
      if (!row.is_array() || static_cast<int>(row.size()) != cols)
        fail(where,
             name + " row " + std::to_string(r) + " must hold " + std::to_string(cols) + " numbers (" + shape + ")");
      for (int c = 0; c < cols; ++c)
        M(r, c) = number(row[static_cast<std::size_t>(c)], where,
                         name + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
    return M;
  }
  if (static_cast<int>(j.size()) != rows * cols)
    fail(where, name + " must hold " + std::to_string(rows * cols) + " numbers (" + shape + "), got " +
                    std::to_string(j.size()));
  for (int i = 0; i < rows * cols; ++i)
    M(i / cols, i % cols) = number(j[static_cast<std::size_t>(i)], where, name + "[" + std::to_string(i) + "]");
  return M;
}

Eigen::Vector2i size_of(const Json& j, const std::string& where, const std::string& name) {
  const Eigen::MatrixXd s = matrix(j, 2, 1, where, name);
  return calib_detail::image_size(s(0), s(1), where, name);
}

const Json& top_object(const Json& doc, const std::filesystem::path& path, const char* format) {
  if (!doc.is_object() || doc.empty())
    fail(path.string(), std::string("expected a non-empty JSON object of cameras (") + format + " calibration)");
  return doc;
}

}  // namespace

Rig import_4da(const std::filesystem::path& path) {
  const Json doc = parse_json(path);
  Rig rig;
  for (const auto& [id, cam] : top_object(doc, path, "4D Association").items()) {
    const std::string where = calib_detail::camera_where(path, id);
    const Eigen::Matrix3d K = matrix(key(cam, "K", where), 3, 3, where, "K");
    const Eigen::MatrixXd RT = matrix(key(cam, "RT", where), 3, 4, where, "RT");
    const Eigen::Vector2i size = size_of(key(cam, "imgSize", where), where, "imgSize");
    rig.cameras.push_back(calib_detail::camera_from_world_to_camera(id, CameraKind::kRgb, size, K, Distortion{},
                                                                    RT.leftCols<3>(), RT.col(3), where));
  }
  calib_detail::check_rig_ids(rig, path.string());
  return rig;
}

Rig import_voxelpose(const std::filesystem::path& path, const VoxelPoseOptions& options) {
  const Json doc = parse_json(path);
  calib_detail::check_image_size(options.image_size, path.string(), "VoxelPose image size option");
  Rig rig;
  for (const auto& [id, cam] : top_object(doc, path, "VoxelPose").items()) {
    const std::string where = calib_detail::camera_where(path, id);
    const Eigen::Matrix3d R = matrix(key(cam, "R", where), 3, 3, where, "R");
    const Eigen::Vector3d T_mm = matrix(key(cam, "T", where), 3, 1, where, "T");
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    K(0, 0) = number(key(cam, "fx", where), where, "fx");
    K(1, 1) = number(key(cam, "fy", where), where, "fy");
    K(0, 2) = number(key(cam, "cx", where), where, "cx");
    K(1, 2) = number(key(cam, "cy", where), where, "cy");
    const Eigen::Vector3d k = matrix(key(cam, "k", where), 3, 1, where, "k");
    const Eigen::Vector2d p = matrix(key(cam, "p", where), 2, 1, where, "p");
    // VoxelPose's project_point_radial is OpenCV's model with k = (k1 k2 k3), p = (p1 p2).
    const Distortion dist{k[0], k[1], p[0], p[1], k[2]};
    rig.cameras.push_back(
        calib_detail::camera_from_center(id, CameraKind::kRgb, options.image_size, K, dist, R, T_mm / 1000.0, where));
  }
  calib_detail::check_rig_ids(rig, path.string());
  return rig;
}

Rig import_panoptic(const std::filesystem::path& path, const PanopticOptions& options) {
  const Json doc = parse_json(path);
  const std::string file = path.string();
  const Json& cams = key(doc, "cameras", file);
  if (!cams.is_array()) fail(file, "'cameras' must be a list");

  // Select by name (in the requested order) or by type (in file order).
  std::vector<const Json*> selected;
  auto name_of = [&](const Json& c, std::size_t i) {
    return text(key(c, "name", file + ": cameras[" + std::to_string(i) + "]"), file, "camera name");
  };
  if (!options.names.empty()) {
    for (const std::string& want : options.names) {
      const Json* found = nullptr;
      for (std::size_t i = 0; i < cams.size() && !found; ++i)
        if (name_of(cams[i], i) == want) found = &cams[i];
      if (!found) fail(file, "no camera named '" + want + "'");
      selected.push_back(found);
    }
  } else {
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const std::string where = file + ": cameras[" + std::to_string(i) + "]";
      const std::string type = text(key(cams[i], "type", where), where, "type");
      if (std::find(options.types.begin(), options.types.end(), type) != options.types.end())
        selected.push_back(&cams[i]);
    }
    if (selected.empty()) fail(file, "no camera of the requested types");
  }

  const Eigen::Matrix3d A = panoptic_axes_to_z_up();
  Rig rig;
  for (const Json* cam : selected) {
    const std::string id = text(key(*cam, "name", file), file, "camera name");
    const std::string where = calib_detail::camera_where(path, id);
    const std::string type = text(key(*cam, "type", where), where, "type");
    const Eigen::Vector2i size = size_of(key(*cam, "resolution", where), where, "resolution");
    const Eigen::Matrix3d K = matrix(key(*cam, "K", where), 3, 3, where, "K");
    const Eigen::VectorXd d = matrix(key(*cam, "distCoef", where), 5, 1, where, "distCoef");
    Eigen::Matrix3d R = matrix(key(*cam, "R", where), 3, 3, where, "R");
    Eigen::Vector3d t = matrix(key(*cam, "t", where), 3, 1, where, "t");
    if (options.to_z_up_metres) {
      // x_cam(cm) = R·X_pan + t with X_pan = 100·Aᵀ·X → x_cam(m) = (R·Aᵀ)·X + t/100.
      R = R * A.transpose();
      t /= 100.0;
    }
    const CameraKind kind = type == "kinect-color" ? CameraKind::kRgbd : CameraKind::kRgb;
    rig.cameras.push_back(calib_detail::camera_from_world_to_camera(
        id, kind, size, K, Distortion{d[0], d[1], d[2], d[3], d[4]}, R, t, where));
  }
  calib_detail::check_rig_ids(rig, file);
  return rig;
}

}  // namespace edgescene
