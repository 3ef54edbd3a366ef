#include "sensor/sensor_node.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "core/semantic_classes.hpp"
#include "sensor/person_detector.hpp"
#include "sensor/pose_estimator.hpp"
#include "sensor/composite_segmenter.hpp"
#include "sensor/segmenter.hpp"
#include "sensor/sensor_node_options.hpp"

namespace edgescene::sensor {
namespace {

using clock_type = std::chrono::steady_clock;
double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

bool depth_ok(const DepthImage& d) { return !d.empty() && d.consistent() && d.channels == 1; }

}  // namespace

struct SensorNode::Impl {
  Camera camera;
  SensorNodeOptions options;
  SensorModels models;
  ThermalDetector thermal_detector;
  std::optional<Feedback> feedback;
  double feedback_delay = -1;
  std::optional<Stamp> last_detector, last_cloud;
  Detections tracked;  ///< next frame's person crops (from this frame's keypoints)
  SensorCounters counters;

  Impl(Camera c, const SensorNodeOptions& o, SensorModels m)
      : camera(std::move(c)), options(o), models(std::move(m)), thermal_detector(o.thermal_detector) {
    if (!models.segmenter && options.default_segmenter && options.ground_from_extrinsics)
      models.segmenter =
          std::make_unique<CompositeSegmenter>(camera.K(), camera.T_world_camera(), options.floor_z, options.composite);
  }

  bool cloud_due(Stamp stamp) const {
    return !last_cloud || stamp < *last_cloud || to_seconds(stamp - *last_cloud) >= options.cloud_period;
  }
  bool detector_due(Stamp stamp) const {
    return !last_detector || stamp < *last_detector || to_seconds(stamp - *last_detector) > options.detector_period ||
           tracked.empty();
  }
  const Feedback* usable_feedback(Stamp stamp) {
    if (!options.use_feedback || !feedback) return nullptr;
    const double dt = to_seconds(stamp - feedback->sensor_stamp);
    if (dt >= 0 && dt < options.feedback.max_delay) return &*feedback;
    ++counters.feedback_stale;
    return nullptr;
  }

  // Depth pixels per colour pixel, or 0 when the depth cannot be used with this colour size.
  double depth_scale(const DepthImage& d, int w, int h) {
    if (d.empty()) return 0;
    if (!depth_ok(d) || w <= 0 || h <= 0) return ++counters.bad_depth, 0;
    const double sx = static_cast<double>(d.width) / w, sy = static_cast<double>(d.height) / h;
    if (std::abs(sx - sy) > 1e-3 * std::max(sx, sy)) return ++counters.bad_depth, 0;
    return sx;
  }

  SensorOutput run_heatmaps(const HeatmapFrame& f) {
    ++counters.frames;
    SensorOutput out;
    out.poses.camera_id = f.camera_id.empty() ? camera.id : f.camera_id;
    out.poses.stamp = f.stamp;
    const int W = f.image_width > 0 ? f.image_width : camera.image_size.x();
    const int H = f.image_height > 0 ? f.image_height : camera.image_size.y();
    auto t0 = clock_type::now();
    FusedHeatmaps fused = fuse_heatmaps(f);
    const Feedback* fb = fused.feedback;
    std::vector<Person2D> kept = confident_persons(decode_persons(fused));
    tracked = crops_from_keypoints(kept, options.tracking);
    if (fb) {
      readd_occluded(*fb, fused.assign, kept);
      out.poses.feedback_delay = feedback_delay;
      ++counters.feedback_used;
    }
    out.timings.fusion_ms = ms_since(t0);
    // 2.5D keypoints.
    t0 = clock_type::now();
    const double ds = depth_scale(f.depth, W, H);
    if (ds > 0) estimate_keypoint_depths(kept, f.depth, options.depth, ds);
    out.timings.depth_ms = ms_since(t0);
    out.poses.persons = std::move(kept);
    // Semantic cloud when the segmentation came with this frame.
    if (!f.segmentation.empty() && ds > 0) {
      t0 = clock_type::now();
      if (!f.segmentation.consistent())
        ++counters.bad_logits;
      else
        build_cloud(f, ds, out);
      out.timings.cloud_ms = ms_since(t0);
    }
    return out;
  }

  // The frame's usable heatmaps, fused with the feedback persons they were associated with.
  struct FusedHeatmaps {
    std::vector<JointHeatmaps> hms;
    std::vector<JointHeatmaps> own;  ///< before fusion, when localise_on_own_heatmap (else empty)
    std::vector<int> assign;         ///< per heatmap: its feedback person, or −1
    const Feedback* feedback = nullptr;
  };
  FusedHeatmaps fuse_heatmaps(const HeatmapFrame& f) {
    FusedHeatmaps r;
    r.hms.reserve(f.persons.size());
    for (const auto& h : f.persons) {
      if (h.consistent() && h.width > 0 && h.height > 0)
        r.hms.push_back(h);
      else
        ++counters.bad_heatmaps;
    }
    r.feedback = usable_feedback(f.stamp);
    r.assign.assign(r.hms.size(), -1);
    if (!r.feedback) return r;
    std::vector<Eigen::Vector4d> boxes;
    for (const auto& h : r.hms) boxes.push_back(h.box);
    r.assign = associate_feedback(boxes, *r.feedback, options.feedback);
    if (options.feedback.localise_on_own_heatmap) r.own.resize(r.hms.size());
    for (std::size_t i = 0; i < r.hms.size(); ++i) {
      if (r.assign[i] < 0) continue;
      if (options.feedback.localise_on_own_heatmap) r.own[i] = r.hms[i];
      fuse_feedback(r.hms[i], r.feedback->persons[r.assign[i]], options.feedback);
    }
    return r;
  }

  // One person per heatmap: decoded, with the occlusion replacement of its feedback person.
  std::vector<Person2D> decode_persons(const FusedHeatmaps& fused) {
    std::vector<Person2D> persons;
    for (std::size_t i = 0; i < fused.hms.size(); ++i) {
      Person2D p = decode_heatmaps(fused.hms[i], options.decoder);
      if (i < fused.own.size() && fused.assign[i] >= 0) localise_on_own_heatmaps(p, fused.own[i], options.decoder);
      for (auto& k : p.keypoints) k.conf = std::min(1.0, k.conf);  // fused heat may exceed 1
      if (fused.assign[i] >= 0) {
        const FeedbackPerson& from_feedback = fused.feedback->persons[fused.assign[i]];
        p.track_id = from_feedback.track_id;
        apply_occlusion(p, from_feedback);
      }
      p.update_score_and_box();
      p.score = visible_score(p);
      persons.push_back(std::move(p));
    }
    return persons;
  }

  // Human NMS, then the persons confident enough (or with occluded joints from feedback).
  std::vector<Person2D> confident_persons(std::vector<Person2D> persons) const {
    std::vector<Person2D> kept;
    for (int i : human_nms(persons, options.tracking)) {
      Person2D& p = persons[i];
      const bool any_occ =
          std::any_of(p.keypoints.begin(), p.keypoints.end(), [](const Keypoint2D& k) { return k.occluded; });
      const bool confident =
          p.num_valid() >= options.tracking.min_valid_joints && p.score > options.tracking.min_person_score;
      if (p.num_valid() > 0 && (confident || any_occ)) kept.push_back(std::move(p));
    }
    return kept;
  }

  // Re-adds the fully occluded feedback persons that no heatmap took.
  void readd_occluded(const Feedback& fb, const std::vector<int>& assign, std::vector<Person2D>& kept) {
    std::vector<char> used(fb.persons.size(), 0);
    for (int a : assign)
      if (a >= 0) used[a] = 1;
    for (std::size_t j = 0; j < fb.persons.size(); ++j)
      if (!used[j] && mostly_occluded(fb.persons[j], options.feedback)) {
        kept.push_back(occluded_person(fb.persons[j]));
        ++counters.readded;
      }
  }

  // The semantic cloud of a frame with consistent segmentation, the persons' boxes fused as detections.
  void build_cloud(const HeatmapFrame& f, double ds, SensorOutput& out) {
    Detections dets = f.objects;
    for (const Person2D& p : out.poses.persons)
      if (p.score > 0) {
        Detection d;
        d.box = p.box;
        d.score = std::min(0.99, p.score);
        d.cls = semantic::kPerson;
        d.source = DetectionSource::kKeypoints;
        dets.push_back(d);
      }
    SemanticCloudInput in;
    in.depth = &f.depth;
    in.K = depth_intrinsics(ds);
    in.logits = &f.segmentation;
    in.detections = &dets;
    if (options.ground_from_extrinsics) in.T_world_camera = camera.T_world_camera();
    in.floor_z = options.floor_z;
    in.colour_to_depth = ds;
    SemanticCloudStats st;
    try {
      SemanticCloud c = build_semantic_cloud(in, options.cloud, &st);
      c.sensor_id = out.poses.camera_id;
      c.stamp = f.stamp;
      counters.invalid_depth_px += static_cast<long>(st.invalid_depth);
      out.cloud = std::move(c);
      last_cloud = f.stamp;
    } catch (const std::invalid_argument&) {
      ++counters.bad_logits;
    }
  }

  // The colour camera's intrinsics scaled to the depth image (ds depth pixels per colour pixel;
  // pixel centres at +0.5).
  Eigen::Matrix3d depth_intrinsics(double ds) const {
    Eigen::Matrix3d K = camera.K();
    K.row(0) *= ds;
    K.row(1) *= ds;
    K(0, 2) = (camera.K()(0, 2) + 0.5) * ds - 0.5;
    K(1, 2) = (camera.K()(1, 2) + 0.5) * ds - 0.5;
    K(2, 2) = 1;
    return K;
  }

  SensorOutput run_frame(const SensorFrame& f) {
    if (f.rgb.empty() || !f.rgb.consistent() || f.rgb.channels != 3)
      throw std::invalid_argument("SensorNode::process: empty or malformed RGB image (camera " + camera.id + ")");
    if (!models.pose) throw std::logic_error("SensorNode::process(SensorFrame): no pose model");
    HeatmapFrame hf;
    hf.camera_id = f.camera_id;
    hf.stamp = f.stamp;
    hf.image_width = f.rgb.width;
    hf.image_height = f.rgb.height;
    const double ds = depth_scale(f.depth, f.rgb.width, f.rgb.height);
    if (ds > 0) hf.depth = f.depth;
    SensorTimings tm;
    auto t0 = clock_type::now();
    Detections persons;
    if (detector_due(f.stamp)) {
      if (!models.detector) throw std::logic_error("SensorNode::process(SensorFrame): no detector model");
      Detections dets = models.detector->detect(f.rgb);
      for (const Detection& d : dets) (d.cls == semantic::kPerson ? persons : hf.objects).push_back(d);
      add_thermal(f, persons);
      std::stable_sort(persons.begin(), persons.end(), [](auto& a, auto& b) { return a.score > b.score; });
      if (static_cast<int>(persons.size()) > options.top_k) persons.resize(options.top_k);
      if (static_cast<int>(hf.objects.size()) > options.top_k) hf.objects.resize(options.top_k);
      last_detector = f.stamp;
    } else {
      persons = tracked;
    }
    tm.detect_ms = ms_since(t0);
    t0 = clock_type::now();
    std::vector<Eigen::Vector4d> boxes;
    for (const Detection& d : persons) boxes.push_back(d.box);
    if (!boxes.empty()) hf.persons = models.pose->estimate(f.rgb, boxes);
    for (std::size_t i = 0; i < hf.persons.size() && i < persons.size(); ++i)
      hf.persons[i].box_score = persons[i].score;
    tm.pose_ms = ms_since(t0);
    if (models.segmenter && ds > 0 && cloud_due(f.stamp)) {
      t0 = clock_type::now();
      Detections seg_boxes = hf.objects;  // persons too: a composite segmenter paints their boxes
      seg_boxes.insert(seg_boxes.end(), persons.begin(), persons.end());
      hf.segmentation = models.segmenter->segment(f, seg_boxes);
      tm.segment_ms = ms_since(t0);
    }
    SensorOutput out = run_heatmaps(hf);
    out.timings.detect_ms = tm.detect_ms;
    out.timings.pose_ms = tm.pose_ms;
    out.timings.segment_ms = tm.segment_ms;
    return out;
  }

  void add_thermal(const SensorFrame& f, Detections& persons) {
    if (!options.thermal || f.thermal.empty() || f.depth.empty()) return;
    Detections th;
    try {
      th = thermal_detector.detect(f.thermal);
    } catch (const std::invalid_argument&) {
      return;
    }
    const std::size_t rgb_count = persons.size();
    for (const Detection& t : th) {
      const auto p = project_thermal_box(t, f.depth, camera.K(), *options.thermal, options.thermal_projection);
      if (!p) continue;
      bool overlaps = false;
      for (std::size_t i = 0; i < rgb_count; ++i)
        overlaps = overlaps || iou(persons[i].box, p->box) >= options.thermal_max_iou;
      if (!overlaps) persons.push_back(*p);
    }
  }
};

SensorNode::SensorNode(Camera camera, const SensorNodeOptions& options, SensorModels models)
    : impl_(std::make_unique<Impl>(std::move(camera), options, std::move(models))) {}
SensorNode::~SensorNode() = default;
SensorNode::SensorNode(SensorNode&&) noexcept = default;
SensorNode& SensorNode::operator=(SensorNode&&) noexcept = default;

SensorOutput SensorNode::process(const SensorFrame& frame) { return impl_->run_frame(frame); }
SensorOutput SensorNode::process(const HeatmapFrame& frame) { return impl_->run_heatmaps(frame); }

void SensorNode::apply(const Feedback& feedback, Stamp received) {
  impl_->feedback = feedback;
  impl_->feedback_delay = to_seconds(received - feedback.sensor_stamp);
}

void SensorNode::set_T_world_camera(const Eigen::Isometry3d& T) {
  impl_->camera.set_T_world_camera(T);
  // A composite segmenter (the default one, or one passed in) labels floor and walls from the pose.
  if (auto* composite = dynamic_cast<CompositeSegmenter*>(impl_->models.segmenter.get()))
    composite->set_T_world_camera(T);
}

const Camera& SensorNode::camera() const { return impl_->camera; }
double SensorNode::feedback_delay() const { return impl_->feedback_delay; }
const SensorCounters& SensorNode::counters() const { return impl_->counters; }

}  // namespace edgescene::sensor
