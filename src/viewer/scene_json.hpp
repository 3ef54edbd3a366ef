#pragma once
// The JSON messages the page (web/index.html) understands, built from core and backend types.
// Every message is one object with a "type": scene | persons | map | status.
#include <map>
#include <string>
#include <vector>

#include "backend/map/map_output.hpp"
#include "core/feedback.hpp"
#include "core/person.hpp"
#include "core/rig.hpp"

namespace edgescene::viewer {

struct FrustumOptions {
  double depth = 0.6;  ///< m drawn in front of each camera (display only)
};

/// Cameras as frustums (centre + 4 image-corner points in the world), the class palette, bones.
std::string scene_json(const Rig& rig, const FrustumOptions& options = {});

/// Skeletons with track ids; a joint is marked occluded when the feedback of at least half of the
/// sensors that see it flags it (the map's ray test, DESIGN data flow), so the page draws it in orange.
/// (With 20 sensors, "any sensor" marks nearly every joint: some ray always crosses furniture.)
std::string persons_json(const Persons3D& persons, const std::vector<Feedback>& feedback);

/// The occupied voxels (full set), each [x, y, z, class, prior].
std::string map_json(const map::MapUpdate& update, double voxel_size);

struct SensorStatus {
  std::string id;
  bool connected = false;
  double pose_hz = 0, cloud_hz = 0, kBps = 0;
};

struct Status {
  std::vector<SensorStatus> sensors;
  double fused_hz = 0;
  double latency_p50_ms = -1, latency_p99_ms = -1;  ///< loop latency reported by the sensors; −1 unknown
  long lost = 0, bad = 0;                           ///< bad: every rejected message (the sum of `rejected`)
  long dropped = 0;  ///< valid messages that did not get through (lost, HWM, superseded clouds, stale views)
  std::map<std::string, long> rejected;  ///< rejected messages by reason (net::Rejections)
  int persons = 0;
  long voxels = 0;
};
std::string status_json(const Status& status);

}  // namespace edgescene::viewer
