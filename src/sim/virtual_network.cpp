#include "sim/virtual_network.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "core/semantic_classes.hpp"
#include "sim/detection_model.hpp"  // mix_seed

namespace edgescene::sim {

namespace {

/// The camera at a lower resolution (same field of view): pixel centres map as (u + 0.5)·s − 0.5.
Camera scaled_camera(const Camera& cam, int downsample) {
  if (downsample <= 1) return cam;
  const double s = 1.0 / downsample;
  Eigen::Matrix3d K = cam.K();
  K(0, 0) *= s, K(1, 1) *= s, K(0, 1) *= s;
  K(0, 2) = (K(0, 2) + 0.5) * s - 0.5;
  K(1, 2) = (K(1, 2) + 0.5) * s - 0.5;
  return Camera(cam.id, cam.kind, cam.image_size / downsample, K, cam.distortion, cam.T_world_camera());
}

struct CameraState {
  Camera depth_camera;            ///< the colour camera at depth resolution
  RayTable rays;                  ///< RGB-D only (RGB cameras render their static depth once, then drop it)
  DepthImage static_depth;        ///< noiseless hall without people (every camera: static occlusion test)
  LabelImage static_labels;       ///< RGB-D only
  int static_version = -1;        ///< moves_done() the static render was made for
  std::vector<float> noise;       ///< unit-normal depth noise pattern, refreshed with every cloud
  std::optional<Camera> thermal;  ///< thermal camera (pose from the rig's thermal block)
  RayTable thermal_rays;
  DepthImage thermal_static_depth;
  LabelImage thermal_static_labels;
};

/// Object groups a COCO detector reports (chair, dining table, tv): one box per object name.
struct DetectableObject {
  std::string name;
  int cls = -1, coco = -1;
};

}  // namespace

struct VirtualSensorNetwork::Impl {
  HallScene scene;
  Rig rig;
  RigExtras extras;
  VirtualNetworkOptions o;
  People people;
  SceneRaycaster raycaster;
  std::vector<CameraState> cams;
  std::vector<DetectableObject> objects;
  int next = 0;
  int geometry_version = -1;
  int cloud_frames = 30;

  Impl(HallScene s, Rig r, RigExtras e, const VirtualNetworkOptions& opt)
      : scene(std::move(s)),
        rig(std::move(r)),
        extras(std::move(e)),
        o(opt),
        people(scene, o.people),
        raycaster(scene.size, scene.boxes_at(0)) {
    if (rig.size() == 0) throw std::invalid_argument("VirtualSensorNetwork: empty rig");
    if (!(o.frame_rate > 0) || !(o.cloud_period_s > 0)) throw std::invalid_argument("VirtualSensorNetwork: bad rates");
    cloud_frames = std::max(1, static_cast<int>(std::lround(o.cloud_period_s * o.frame_rate)));
    cams.resize(rig.size());
    for (std::size_t c = 0; c < rig.size(); ++c) {
      const Camera& cam = rig.cameras[c];
      cams[c].depth_camera = scaled_camera(cam, o.depth_downsample);
      if (cam.kind == CameraKind::kRgbd) cams[c].rays = make_ray_table(cams[c].depth_camera);
      const auto it = extras.find(cam.id);
      if (it != extras.end() && it->second.thermal) {
        const SensorBlock& b = *it->second.thermal;
        cams[c].thermal = Camera(cam.id + "_thermal", CameraKind::kRgb, b.image_size, b.K, b.distortion,
                                 cam.T_world_camera() * b.T_camera_sensor);
        cams[c].thermal_rays = make_ray_table(*cams[c].thermal);
      }
    }
    for (const auto& ob : scene.objects) {
      const Box& b = ob.box;
      int coco = -1;
      if (b.cls == semantic::kChair)
        coco = 56;
      else if (b.cls == semantic::kTable && b.max.z() < 1.2)
        coco = 60;  // tables, not shelves
      else if (b.cls == semantic::kComputer)
        coco = 62;
      if (coco < 0 || std::any_of(objects.begin(), objects.end(), [&](const auto& d) { return d.name == ob.name; }))
        continue;
      objects.push_back({ob.name, b.cls, coco});
    }
  }

  double time_of(int k) const { return k / o.frame_rate; }
  Stamp stamp_of(int k) const { return o.start_stamp + from_seconds(time_of(k)); }
  bool cloud_due(int c, int k) const {
    return rig.cameras[c].kind == CameraKind::kRgbd && (k + c * 7) % cloud_frames == 0;  // staggered
  }
  bool thermal_due(int c, int k) const {
    if (!o.thermal || !cams[c].thermal) return false;
    const auto slot = [&](int f) { return static_cast<long>(std::floor(f * o.thermal_rate / o.frame_rate)); };
    return k == 0 || slot(k) != slot(k - 1);
  }

  static constexpr double kOcclusionMargin = 0.02;  ///< m; a joint on a surface is not hidden by it

  PersonInView view_of(const Camera& cam, const Person3D& p, int i, const DepthImage* static_depth) const {
    PersonInView v;
    v.person = i;
    v.distance = (p.joints[kMidHip].pos - cam.center()).norm();
    for (int j = 0; j < sensor::kCocoJoints; ++j) {
      const Eigen::Vector3d X = p.joints[j].pos;
      const Eigen::Vector3d Xc = cam.to_camera(X);
      v.depth[j] = Xc.z();
      v.vis[j] = JointVisibility::kOutside;
      if (Xc.z() < o.min_joint_depth) continue;
      v.px[j] = cam.project_camera(Xc);
      if (!cam.in_image(v.px[j])) continue;
      // Static geometry: the hall's depth at the joint's pixel is in front of the joint. People: ray cast.
      const double s = static_cast<double>(static_depth->width) / cam.image_size.x();
      const int u =
          std::clamp(static_cast<int>(std::lround((v.px[j].x() + 0.5) * s - 0.5)), 0, static_depth->width - 1);
      const int w =
          std::clamp(static_cast<int>(std::lround((v.px[j].y() + 0.5) * s - 0.5)), 0, static_depth->height - 1);
      const float z_static = static_depth->at(u, w);
      const bool by_scene = z_static > 0 && z_static < Xc.z() - kOcclusionMargin;
      const bool by_people = !by_scene && raycaster.blocker(cam.center(), X, i) >= 0;
      v.vis[j] = by_scene || by_people ? JointVisibility::kOccluded : JointVisibility::kVisible;
    }
    return v;
  }

  sensor::Detections detect_objects(const Camera& cam, double t, std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    sensor::Detections dets;
    for (const auto& ob : objects) {
      const auto boxes = scene.object_boxes(ob.name, t);
      Eigen::Vector3d lo = boxes[0].min, hi = boxes[0].max;
      for (const Box& b : boxes) lo = lo.cwiseMin(b.min), hi = hi.cwiseMax(b.max);
      const Eigen::Vector3d centre = 0.5 * (lo + hi);
      double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
      bool ok = true;
      for (int k = 0; k < 8 && ok; ++k) {
        const Eigen::Vector3d X(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
        const Eigen::Vector3d Xc = cam.to_camera(X);
        if (Xc.z() < 0.3)
          ok = false;
        else {
          const Eigen::Vector2d px = cam.project_camera(Xc);
          x0 = std::min(x0, px.x()), y0 = std::min(y0, px.y()), x1 = std::max(x1, px.x()), y1 = std::max(y1, px.y());
        }
      }
      if (!ok) continue;
      x0 = std::max(x0, 0.0), y0 = std::max(y0, 0.0);
      x1 = std::min(x1, cam.image_size.x() - 1.0), y1 = std::min(y1, cam.image_size.y() - 1.0);
      if (x1 - x0 < 8 || y1 - y0 < 8) continue;
      // Seen when the ray to its centre ends on it (within its half-diagonal).
      const Eigen::Vector3d d = (centre - cam.center()).normalized();
      const RayHit h = raycaster.cast(cam.center(), d);
      if (!(std::abs(h.t - (centre - cam.center()).norm()) < 0.5 * (hi - lo).norm())) continue;
      sensor::Detection det;
      det.box = {x0, y0, x1, y1};
      det.score =
          o.perception.object_score_min + (o.perception.object_score_max - o.perception.object_score_min) * unit(rng);
      det.cls = ob.cls;
      det.coco_class = ob.coco;
      det.source = sensor::DetectionSource::kRgb;
      dets.push_back(det);
    }
    return dets;
  }

  SimFrame step() {
    const int k = next++;
    SimFrame f;
    f.index = k;
    f.time_s = time_of(k);
    f.stamp = stamp_of(k);
    const double t = f.time_s;
    // Geometry at this instant.
    const int version = scene.moves_done(t);
    if (version != geometry_version) {
      raycaster.set_boxes(scene.boxes_at(t));
      geometry_version = version;
    }
    std::vector<Person3D> persons;
    std::vector<BodyVolume> bodies;
    for (int i = 0; i < people.size(); ++i) {
      persons.push_back(people.pose(i, t));
      bodies.push_back(body_volume(persons.back(), people.scale(i)));
    }
    raycaster.set_bodies(std::move(bodies));
    f.truth.stamp = f.stamp;
    f.truth.persons = persons;
    std::normal_distribution<double> gauss(0.0, 1.0);
    f.views.resize(rig.size());
    for (std::size_t c = 0; c < rig.size(); ++c) {
      const Camera& cam = rig.cameras[c];
      CameraState& cs = cams[c];
      std::mt19937_64 rng(mix_seed(o.seed, static_cast<std::uint64_t>(k) * 4096 + c));
      SimView& v = f.views[c];
      if (cs.static_version != version) {
        if (cam.kind == CameraKind::kRgbd)
          render_static(raycaster, cs.depth_camera, cs.rays, cs.static_depth, cs.static_labels);
        else {
          LabelImage unused;
          render_static(raycaster, cs.depth_camera, make_ray_table(cs.depth_camera), cs.static_depth, unused);
        }
        if (cs.thermal)
          render_static(raycaster, *cs.thermal, cs.thermal_rays, cs.thermal_static_depth, cs.thermal_static_labels);
        cs.static_version = version;
      }
      for (int i = 0; i < people.size(); ++i) v.truth.push_back(view_of(cam, persons[i], i, &cs.static_depth));
      PersonCrops crops = perceive_persons(cam, v.truth, o.perception, rng);
      sensor::HeatmapFrame& hf = v.frame;
      hf.camera_id = cam.id;
      hf.stamp = f.stamp + from_seconds(o.stamp_jitter_ms * 1e-3 * gauss(rng));
      hf.image_width = cam.image_size.x();
      hf.image_height = cam.image_size.y();
      hf.persons = std::move(crops.crops);
      v.crop_labels = std::move(crops.labels);
      const bool cloud = cloud_due(static_cast<int>(c), k);
      if (cam.kind == CameraKind::kRgbd) {
        if (cs.noise.empty() || cloud) {
          std::mt19937_64 nrng(mix_seed(o.seed ^ 0xD455, static_cast<std::uint64_t>(k) * 4096 + c));
          cs.noise = unit_normal_pattern(cs.static_depth.data.size(), nrng);
        }
        DepthImage clean = cs.static_depth;
        LabelImage labels = cs.static_labels;
        overlay_bodies(raycaster, cs.depth_camera, cs.rays, clean, labels);
        apply_depth_noise(clean, cs.noise, o.depth_noise, hf.depth);
        if (cloud) {
          hf.segmentation = segmentation_logits(labels, semantic::kNumClasses, o.perception, rng);
          hf.segmentation.image_width = cam.image_size.x();  // the grid covers the colour image
          hf.segmentation.image_height = cam.image_size.y();
          hf.objects = detect_objects(cam, t, rng);
        }
      }
      if (thermal_due(static_cast<int>(c), k)) {
        DepthImage d = cs.thermal_static_depth;
        LabelImage l = cs.thermal_static_labels;
        overlay_bodies(raycaster, *cs.thermal, cs.thermal_rays, d, l);
        v.thermal = thermal_image(l, o.thermal_model);
      }
    }
    return f;
  }
};

VirtualSensorNetwork::VirtualSensorNetwork(HallScene scene, Rig rig, RigExtras extras, const VirtualNetworkOptions& o)
    : impl_(std::make_unique<Impl>(std::move(scene), std::move(rig), std::move(extras), o)) {}
VirtualSensorNetwork::~VirtualSensorNetwork() = default;
VirtualSensorNetwork::VirtualSensorNetwork(VirtualSensorNetwork&&) noexcept = default;
VirtualSensorNetwork& VirtualSensorNetwork::operator=(VirtualSensorNetwork&&) noexcept = default;

SimFrame VirtualSensorNetwork::step() { return impl_->step(); }
void VirtualSensorNetwork::seek(int k) {
  if (k < 0) throw std::invalid_argument("VirtualSensorNetwork::seek: negative frame");
  impl_->next = k;
}
int VirtualSensorNetwork::next_index() const { return impl_->next; }
Stamp VirtualSensorNetwork::stamp_of(int k) const { return impl_->stamp_of(k); }
bool VirtualSensorNetwork::cloud_due(int c, int k) const { return impl_->cloud_due(c, k); }
const HallScene& VirtualSensorNetwork::scene() const { return impl_->scene; }
const Rig& VirtualSensorNetwork::rig() const { return impl_->rig; }
const RigExtras& VirtualSensorNetwork::extras() const { return impl_->extras; }
const People& VirtualSensorNetwork::people() const { return impl_->people; }
const VirtualNetworkOptions& VirtualSensorNetwork::options() const { return impl_->o; }

VirtualSensorNetwork make_default_network(const VirtualNetworkOptions& options, const HallRigOptions& rig_options) {
  HallScene scene = default_hall();
  RigExtras extras;
  Rig rig = make_hall_rig(scene, rig_options, &extras);
  return VirtualSensorNetwork(std::move(scene), std::move(rig), std::move(extras), options);
}

}  // namespace edgescene::sim
