#include "viewer/scene_json.hpp"

#include <nlohmann/json.hpp>

#include "core/occluded_joints.hpp"
#include "core/semantic_classes.hpp"
#include "core/skeleton.hpp"

namespace edgescene::viewer {

using nlohmann::json;

namespace {
json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
double r3(double v) { return std::round(v * 1000) / 1000; }  // mm is plenty for display, shorter messages
}  // namespace

std::string scene_json(const Rig& rig, const FrustumOptions& options) {
  json cams = json::array();
  for (const Camera& c : rig.cameras) {
    const double w = c.image_size.x(), h = c.image_size.y();
    json corners = json::array();
    for (const Eigen::Vector2d& px :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, h), Eigen::Vector2d(0, h)})
      corners.push_back(vec(c.back_project(px, options.depth)));  // back_project gives world points
    cams.push_back({{"id", c.id},
                    {"kind", c.kind == CameraKind::kRgbd ? "rgbd" : "rgb"},
                    {"center", vec(c.center())},
                    {"corners", corners}});
  }
  json palette = json::array();
  for (int k = 0; k < semantic::kNumClasses; ++k) {
    const auto col = semantic::class_color(k);
    palette.push_back({{"name", semantic::class_name(k)}, {"rgb", {col.r, col.g, col.b}}});
  }
  json bones = json::array();
  for (const Bone& b : bone_priors()) bones.push_back({b.a, b.b});
  return json{{"type", "scene"}, {"cameras", cams}, {"palette", palette}, {"bones", bones}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string persons_json(const Persons3D& persons, const std::vector<Feedback>& feedback) {
  json ps = json::array();
  for (const Person3D& p : persons.persons) {
    const std::array<bool, kNumJoints> occ = occluded_joints(p.id, feedback);
    json joints = json::array();
    for (int j = 0; j < kNumJoints; ++j) {
      const Joint3D& q = p.joints[j];
      if (!q.valid()) {
        joints.push_back(nullptr);
        continue;
      }
      joints.push_back({r3(q.pos.x()), r3(q.pos.y()), r3(q.pos.z()), occ[j] ? 1 : 0});
    }
    ps.push_back({{"id", p.id}, {"joints", joints}});
  }
  return json{{"type", "persons"}, {"stamp", persons.stamp}, {"persons", ps}}.dump(-1, ' ', false,
                                                                                   json::error_handler_t::replace);
}

std::string map_json(const map::MapUpdate& update, double voxel_size) {
  json vs = json::array();
  for (const auto& v : update.voxels)
    vs.push_back({r3(v.position.x()), r3(v.position.y()), r3(v.position.z()), v.cls, v.prior ? 1 : 0});
  return json{{"type", "map"}, {"stamp", update.stamp}, {"voxel", voxel_size}, {"voxels", vs}}.dump();
}

std::string status_json(const Status& s) {
  json sensors = json::array();
  int connected = 0;
  for (const auto& x : s.sensors) {
    connected += x.connected ? 1 : 0;
    sensors.push_back(
        {{"id", x.id}, {"connected", x.connected}, {"pose_hz", x.pose_hz}, {"cloud_hz", x.cloud_hz}, {"kBps", x.kBps}});
  }
  json j{{"type", "status"},     {"sensors", sensors}, {"connected", connected}, {"fused_hz", s.fused_hz},
         {"lost", s.lost},       {"bad", s.bad},       {"dropped", s.dropped},   {"rejected", s.rejected},
         {"persons", s.persons}, {"voxels", s.voxels}};
  j["latency_p50_ms"] = s.latency_p50_ms >= 0 ? json(s.latency_p50_ms) : json(nullptr);
  j["latency_p99_ms"] = s.latency_p99_ms >= 0 ? json(s.latency_p99_ms) : json(nullptr);
  return j.dump(-1, ' ', false, json::error_handler_t::replace);  // ids come from the wire
}

}  // namespace edgescene::viewer
