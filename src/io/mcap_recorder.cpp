#include "io/mcap_recorder.hpp"

#include <algorithm>
#include <cstring>
#include <span>

#include "core/occluded_joints.hpp"
#include "core/semantic_classes.hpp"
#include "core/skeleton.hpp"

namespace edgescene::io {
namespace {

// The viewer's colours (web/index.html: SKELETON 0x00ffa0, OCCLUDED 0xff8c00).
constexpr RosColor kSkeleton{0.f, 1.f, 160.f / 255.f, 1.f};
constexpr RosColor kOccluded{1.f, 140.f / 255.f, 0.f, 1.f};
constexpr const char* kWorldFrame = "map";

std::uint64_t log_time(Stamp s) { return s > 0 ? static_cast<std::uint64_t>(s) : 0; }

}  // namespace

std::vector<RosMarker> skeleton_markers(const Persons3D& persons, const std::vector<Feedback>& feedback,
                                        const McapRecorderOptions& options) {
  const RosHeader header{persons.stamp, kWorldFrame};
  std::vector<RosMarker> out;
  RosMarker clear;
  clear.header = header;
  clear.action = RosMarker::kDeleteAll;
  out.push_back(clear);
  for (const Person3D& p : persons.persons) {
    const std::array<bool, kNumJoints> occluded = occluded_joints(p.id, feedback);
    RosMarker bones, joints, label;
    bones.header = joints.header = label.header = header;
    bones.ns = "bones", joints.ns = "joints", label.ns = "ids";
    bones.id = joints.id = label.id = p.id;
    bones.type = RosMarker::kLineList;
    bones.scale = Eigen::Vector3d(options.bone_width_m, 0, 0);
    bones.color = kSkeleton;
    for (const Bone& b : bone_priors())
      if (p.joints[b.a].valid() && p.joints[b.b].valid()) {
        bones.points.push_back(p.joints[b.a].pos);
        bones.points.push_back(p.joints[b.b].pos);
      }
    joints.type = RosMarker::kSphereList;
    joints.scale = Eigen::Vector3d::Constant(options.joint_size_m);
    joints.color = kSkeleton;
    double top = -1e9;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int j = 0; j < kNumJoints; ++j) {
      if (!p.joints[j].valid()) continue;
      joints.points.push_back(p.joints[j].pos);
      joints.colors.push_back(occluded[j] ? kOccluded : kSkeleton);
      top = std::max(top, p.joints[j].pos.z());
      centre += p.joints[j].pos;
    }
    if (joints.points.empty()) continue;
    centre /= static_cast<double>(joints.points.size());
    label.type = RosMarker::kTextViewFacing;
    label.position = Eigen::Vector3d(centre.x(), centre.y(), top + 0.3);
    label.scale = Eigen::Vector3d(0, 0, options.text_height_m);
    label.color = kSkeleton;
    label.text = std::to_string(p.id);
    out.push_back(std::move(bones));
    out.push_back(std::move(joints));
    out.push_back(std::move(label));
  }
  return out;
}

RosPointCloud2 semantic_point_cloud(const RosHeader& header, const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<int>& labels, const std::vector<float>& confidences) {
  RosPointCloud2 c;
  c.header = header;
  c.width = static_cast<std::uint32_t>(points.size());
  c.fields = {{"x", 0}, {"y", 4}, {"z", 8}, {"rgb", 12}, {"label", 16, RosPointField::kUint32}, {"confidence", 20}};
  c.point_step = 24;
  c.data.resize(points.size() * c.point_step);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* d = c.data.data() + i * c.point_step;
    const semantic::Rgb rgb = semantic::class_color(labels[i]);
    const std::uint32_t packed = (std::uint32_t{rgb.r} << 16) | (std::uint32_t{rgb.g} << 8) | rgb.b;
    const auto label = static_cast<std::uint32_t>(std::max(labels[i], 0));
    std::memcpy(d, points[i].data(), 12);
    std::memcpy(d + 12, &packed, 4);  // PCL's convention: the packed bytes read as a float32 field
    std::memcpy(d + 16, &label, 4);
    std::memcpy(d + 20, &confidences[i], 4);
  }
  return c;
}

McapRecorder::McapRecorder(const std::filesystem::path& path, Rig rig, const McapRecorderOptions& options)
    : rig_(std::move(rig)), options_(options) {
  if (!path.empty()) writer_.emplace(path, options.writer);
}

McapRecorder::~McapRecorder() = default;  // the writer completes the file

void McapRecorder::close() {
  if (writer_) writer_->close();
}

std::uint16_t McapRecorder::channel(const std::string& topic, const RosSchema& schema) {
  if (auto it = channels_.find(topic); it != channels_.end()) return it->second;
  auto s = schemas_.find(schema.name);
  if (s == schemas_.end()) {
    const auto* text = reinterpret_cast<const std::uint8_t*>(schema.text.data());
    s = schemas_.emplace(schema.name, writer_->add_schema(schema.name, "ros2msg", {text, schema.text.size()})).first;
  }
  return channels_[topic] = writer_->add_channel(s->second, topic, "cdr");
}

void McapRecorder::write(const std::string& topic, const RosSchema& schema, Stamp stamp, const Bytes& data) {
  if (writer_) writer_->write(channel(topic, schema), log_time(stamp), log_time(stamp), data);
  for (Ros2Sink* sink : sinks_) sink->write(topic, schema, log_time(stamp), data);
  ++summary_.messages[topic];
}

void McapRecorder::maybe_write_rig(Stamp stamp) {
  if (rig_written_ && to_seconds(stamp - last_rig_stamp_) < options_.tf_period_s) return;
  rig_written_ = true;
  last_rig_stamp_ = stamp;
  std::vector<RosTransform> tf;
  for (const Camera& c : rig_.cameras) {
    RosTransform t;
    t.header = {stamp, kWorldFrame};
    t.child_frame_id = c.id;
    t.translation = c.T_world_camera().translation();
    t.rotation = Eigen::Quaterniond(c.T_world_camera().rotation()).normalized();
    tf.push_back(t);
  }
  write("/tf", tf_message_schema(), stamp, encode_tf_message(tf));
  for (const Camera& c : rig_.cameras)
    write("/" + c.id + "/camera_info", camera_info_schema(), stamp, encode_camera_info(c, {stamp, c.id}));
}

void McapRecorder::add_pose_view(const PoseView& view) {
  maybe_write_rig(view.stamp);
  write("/" + view.camera_id + "/keypoints", pose_view_schema(), view.stamp, encode_pose_view(view));
}

void McapRecorder::add_cloud(const SemanticCloud& cloud) {
  if (!cloud.consistent()) return;
  maybe_write_rig(cloud.stamp);
  std::vector<int> labels(cloud.size());
  std::vector<float> conf(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::span<const float> row = cloud.class_probs(i);
    const auto best = std::max_element(row.begin(), row.end());
    labels[i] = static_cast<int>(best - row.begin());
    conf[i] = *best;
  }
  const RosPointCloud2 pc = semantic_point_cloud({cloud.stamp, cloud.sensor_id}, cloud.points, labels, conf);
  write("/" + cloud.sensor_id + "/semantic_cloud", point_cloud2_schema(), cloud.stamp, encode_point_cloud2(pc));
}

void McapRecorder::add_result(const pose3d::PoseFrameResult& result) {
  maybe_write_rig(result.fused.stamp);
  write("/skeletons", marker_array_schema(), result.fused.stamp,
        encode_marker_array(skeleton_markers(result.fused, result.feedback, options_)));
  summary_.last_skeletons_stamp = result.fused.stamp;
  summary_.last_skeletons_ids.clear();
  for (const Person3D& p : result.fused.persons)
    if (p.num_valid() > 0) summary_.last_skeletons_ids.push_back(p.id);
}

void McapRecorder::add_map(const map::MapUpdate& update) {
  maybe_write_rig(update.stamp);
  std::vector<Eigen::Vector3f> points;
  std::vector<int> labels;
  std::vector<float> conf;
  points.reserve(update.voxels.size());
  summary_.last_map_labels.clear();
  for (const map::OutputVoxel& v : update.voxels) {
    points.push_back(v.position);
    labels.push_back(v.cls);
    conf.push_back(v.prob);
    ++summary_.last_map_labels[v.cls];
  }
  const RosPointCloud2 pc = semantic_point_cloud({update.stamp, kWorldFrame}, points, labels, conf);
  write("/semantic_map", point_cloud2_schema(), update.stamp, encode_point_cloud2(pc));
  summary_.last_map_stamp = update.stamp;
  summary_.last_map_voxels = static_cast<long>(update.voxels.size());
}

}  // namespace edgescene::io
