// Qualisys Track Manager calibration export (`.qca.txt`, XML) reader (conventions: docs/rig-format.md).
//
// The conversion follows Pose2Sim's calibration step (calib_qca_fun / read_qca, BSD-3): QTM gives the
// intrinsics on the sensor's sub-pixel grid (64 sub-pixels per pixel) over the whole sensor, and the
// video image is the `fov_video` window of it; the transform is the camera's pose in the world
// (position in mm; r11…r33 stored by column, so the matrix as written is world → camera) for a camera
// looking down −z with y up, turned by π about x into OpenCV's (+z forward, y down).
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "core/calibration_import.hpp"
#include "core/calibration_import_detail.hpp"

namespace edgescene {

namespace {

using calib_detail::fail;

double attribute(const tinyxml2::XMLElement& e, const char* name, const std::string& where) {
  const char* text = e.Attribute(name);
  if (!text) fail(where, std::string("<") + e.Name() + "> has no attribute '" + name + "'");
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0')
    fail(where, std::string("<") + e.Name() + "> attribute '" + name + "' is not a number ('" + text + "')");
  calib_detail::check_finite(v, where, name);
  return v;
}

const tinyxml2::XMLElement& child(const tinyxml2::XMLElement& e, const char* name, const std::string& where) {
  const tinyxml2::XMLElement* c = e.FirstChildElement(name);
  if (!c) fail(where, std::string("missing <") + name + "> in <" + e.Name() + ">");
  return *c;
}

/// QTM writes "none" for exported or synthetic cameras and "Miqus Video…"/"Oqus … video" for video
/// cameras; marker-only cameras have no video to run on.
bool is_video_model(const char* model) {
  if (!model) return true;
  std::string m(model);
  std::transform(m.begin(), m.end(), m.begin(), [](unsigned char c) { return std::tolower(c); });
  return m == "none" || m.empty() || m.find("video") != std::string::npos;
}

Camera read_camera(const tinyxml2::XMLElement& cam, const std::filesystem::path& path, const QualisysOptions& o) {
  const char* serial = cam.Attribute("serial");
  if (!serial || !*serial) fail(path.string(), "a <camera> has no serial (its id)");
  const std::string where = calib_detail::camera_where(path, serial);
  if (const char* rot = cam.Attribute("viewrotation"); rot && std::string(rot) != "0")
    fail(where, std::string("viewrotation ") + rot +
                    " is not supported (export the calibration with the video rotation applied, viewrotation 0)");
  const auto& fov = child(cam, "fov_video", where);
  const double left = attribute(fov, "left", where), top = attribute(fov, "top", where);
  const double right = attribute(fov, "right", where), bottom = attribute(fov, "bottom", where);
  const Eigen::Vector2i size = calib_detail::image_size(right - left + 1, bottom - top + 1, where, "fov_video size");

  const auto& in = child(cam, "intrinsic", where);
  const double s = o.subpixels;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = attribute(in, "focalLengthU", where) / s;
  K(1, 1) = attribute(in, "focalLengthV", where) / s;
  K(0, 2) = attribute(in, "centerPointU", where) / s - left;
  K(1, 2) = attribute(in, "centerPointV", where) / s - top;
  const double d = o.distortion_scale;
  const Distortion dist{attribute(in, "radialDistortion1", where) * d, attribute(in, "radialDistortion2", where) * d,
                        attribute(in, "tangentalDistortion1", where) * d,
                        attribute(in, "tangentalDistortion2", where) * d,
                        in.Attribute("radialDistortion3") ? attribute(in, "radialDistortion3", where) * d : 0.0};

  const auto& tf = child(cam, "transform", where);
  Eigen::Matrix3d M;
  const char* names[3][3] = {{"r11", "r12", "r13"}, {"r21", "r22", "r23"}, {"r31", "r32", "r33"}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = attribute(tf, names[r][c], where);
  const Eigen::Vector3d C(attribute(tf, "x", where) / 1000, attribute(tf, "y", where) / 1000,
                          attribute(tf, "z", where) / 1000);
  const Eigen::Matrix3d R_cw = Eigen::Vector3d(1, -1, -1).asDiagonal() * M;
  return calib_detail::camera_from_center(serial, CameraKind::kRgb, size, K, dist, R_cw, C, where);
}

}  // namespace

Rig import_qualisys(const std::filesystem::path& path, const QualisysOptions& options) {
  const std::string text = calib_detail::read_file(path);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    fail(path.string(),
         std::string("invalid XML at line ") + std::to_string(doc.ErrorLineNum()) + ": " + doc.ErrorName());
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "calibration")
    fail(path.string(), "not a Qualisys calibration (no <calibration> root element)");
  const tinyxml2::XMLElement* cameras = root->FirstChildElement("cameras");
  if (!cameras) fail(path.string(), "missing <cameras> in <calibration>");
  Rig rig;
  for (const auto* cam = cameras->FirstChildElement("camera"); cam; cam = cam->NextSiblingElement("camera"))
    if (is_video_model(cam->Attribute("model"))) rig.cameras.push_back(read_camera(*cam, path, options));
  calib_detail::check_rig_ids(rig, path.string());
  return rig;
}

}  // namespace edgescene
