#include "apps/demo_world.hpp"

#include <chrono>
#include <cmath>

#include "sim/ring_rig.hpp"
#include "sim/room_depth.hpp"

namespace edgescene::apps {

namespace {

constexpr std::int64_t kDayNs = 86'400'000'000'000;

std::int64_t system_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
std::int64_t day_start_ns() { return system_ns() / kDayNs * kDayNs; }

// The furnished room's furniture, moved to the ring's centre, inside a room whose walls carry the cameras.
sim::RoomScene hall_around(const Rig& rig) {
  sim::RoomScene room = sim::furnished_room();
  const Eigen::Vector3d shift(-(room.room_max.x() + room.room_min.x()) / 2, -(room.room_max.y() + room.room_min.y()) / 2, 0);
  for (auto& b : room.boxes) {
    b.min += shift;
    b.max += shift;
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const Camera& c : rig.cameras) {
    lo = lo.cwiseMin(c.center());
    hi = hi.cwiseMax(c.center());
  }
  room.room_min = {lo.x() - 0.3, lo.y() - 0.3, 0};  // walls 30 cm behind the cameras
  room.room_max = {hi.x() + 0.3, hi.y() + 0.3, std::max(3.2, hi.z() + 0.2)};
  return room;
}

}  // namespace

DemoWorld make_demo_world(const DemoWorldOptions& o) {
  DemoWorld w;
  w.options = o;
  w.rig = sim::make_ceiling_ring_rig(o.cameras);
  for (std::size_t i = 0; i < w.rig.size(); ++i)
    w.rig.cameras[i].kind = i % 2 == 0 ? CameraKind::kRgbd : CameraKind::kRgb;  // half RGB-D, half RGB
  sim::PoseSceneOptions so;
  so.persons = o.persons;
  so.seed = o.seed;
  so.frame_rate = o.rate;
  so.start_stamp = day_start_ns();
  w.scene = std::make_unique<sim::PoseScene>(w.rig, sim::ceiling_ring_area(o.cameras), std::vector<sim::MotionClip>{}, so);
  w.clouds.resize(w.rig.size());
  if (o.clouds) {
    const sim::RoomScene room = hall_around(w.rig);
    for (std::size_t i = 0; i < w.rig.size(); ++i) {
      const Camera& c = w.rig.cameras[i];
      if (c.kind != CameraKind::kRgbd) continue;
      sim::DepthCameraOptions dc;
      dc.seed = static_cast<std::uint32_t>(i + 1);
      const sim::DepthFrame depth = sim::render_depth(room, c.T_world_camera(), dc);
      sim::SemanticCloudOptions co;
      co.seed = static_cast<std::uint32_t>(i + 7);
      SemanticCloud cloud = sim::to_semantic_cloud(depth, co);
      cloud.sensor_id = c.id;
      w.clouds[i] = std::move(cloud);
    }
  }
  return w;
}

int current_frame(const DemoWorld& w) {
  const double t = to_seconds(system_ns() - w.scene->options().start_stamp);
  return static_cast<int>(std::floor(t * w.options.rate));
}

std::int64_t frame_due_ns(const DemoWorld& w, int k) { return w.scene->frame_stamp(k); }

}  // namespace edgescene::apps
