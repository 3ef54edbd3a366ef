#pragma once
// The system's outputs as an MCAP recording of standard ROS 2 channels (docs/interop.md):
//   /tf                       tf2_msgs/msg/TFMessage           every rig camera's pose in `map`
//   /<camera>/camera_info     sensor_msgs/msg/CameraInfo       intrinsics and distortion
//   /skeletons                visualization_msgs/msg/MarkerArray  one per fused frame set: bones, joints
//                             (occluded joints in the viewer's orange), each track's id as text
//   /semantic_map             sensor_msgs/msg/PointCloud2      each map output (x y z rgb label confidence)
//   /<camera>/semantic_cloud  sensor_msgs/msg/PointCloud2      each sensor cloud, in the camera frame
//   /<camera>/keypoints       edgescene_msgs/msg/PoseView      each pose list as the sensor sent it
// Log and publish times are the data's own stamps. /tf and camera_info are written at the first stamp
// and again every tf_period_s of data time, so a reader that seeks anywhere finds them nearby.
// Every encoded message also goes to the extra sinks (io/ros2_sink.hpp: the live Foxglove server); the
// file is optional, so the same encoding serves a live-only run.
// Not thread-safe and starts no thread: the caller serialises the calls.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "backend/map/map_output.hpp"
#include "backend/pose3d/pose_pipeline.hpp"
#include "core/person.hpp"
#include "core/rig.hpp"
#include "core/semantic_cloud.hpp"
#include "io/mcap_writer.hpp"
#include "io/ros2_messages.hpp"
#include "io/ros2_sink.hpp"

namespace edgescene::io {

struct McapRecorderOptions {
  McapWriterOptions writer;
  double tf_period_s = 1.0;     ///< /tf + camera_info again after this much data time (s)
  double joint_size_m = 0.07;   ///< joint sphere diameter (the viewer's joints are about this size)
  double bone_width_m = 0.025;  ///< bone line width
  double text_height_m = 0.15;  ///< track id label height, drawn 0.3 m above the person's highest joint
};

/// What was recorded (tests compare it with what a reader decodes).
struct McapRecordSummary {
  std::map<std::string, long> messages;  ///< per topic
  Stamp last_skeletons_stamp = 0;
  std::vector<int> last_skeletons_ids;
  Stamp last_map_stamp = 0;
  long last_map_voxels = 0;
  std::map<int, long> last_map_labels;  ///< class → voxels
};

/// The markers of one fused frame set: DELETEALL first, then per track a LINE_LIST of bones, a
/// SPHERE_LIST of joints (occluded ones orange) and a TEXT_VIEW_FACING label "<id>", each with id = track id.
std::vector<RosMarker> skeleton_markers(const Persons3D& persons, const std::vector<Feedback>& feedback,
                                        const McapRecorderOptions& options = {});
/// A PointCloud2 with fields x y z (float32), rgb (float32-packed 0x00RRGGBB of the class colour), label
/// (uint32 class), confidence (float32).
RosPointCloud2 semantic_point_cloud(const RosHeader& header, const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<int>& labels, const std::vector<float>& confidences);

class McapRecorder {
 public:
  /// Throws std::runtime_error when the file cannot be created. An empty path: no file, only the sinks.
  McapRecorder(const std::filesystem::path& path, Rig rig, const McapRecorderOptions& options = {});
  /// Every message from now on also goes to `sink` (not owned; it must outlive this recorder).
  void add_sink(Ros2Sink* sink) { sinks_.push_back(sink); }
  ~McapRecorder();
  void add_pose_view(const PoseView& view);
  void add_cloud(const SemanticCloud& cloud);
  void add_result(const pose3d::PoseFrameResult& result);
  void add_map(const map::MapUpdate& update);
  /// Completes the file (summary, footer). Idempotent.
  void close();
  const McapRecordSummary& summary() const { return summary_; }
  std::uint64_t bytes_written() const { return writer_ ? writer_->bytes_written() : 0; }

 private:
  std::uint16_t channel(const std::string& topic, const RosSchema& schema);
  void write(const std::string& topic, const RosSchema& schema, Stamp stamp, const Bytes& data);
  void maybe_write_rig(Stamp stamp);
  Rig rig_;
  McapRecorderOptions options_;
  std::optional<McapWriter> writer_;  ///< none without a file
  std::vector<Ros2Sink*> sinks_;
  std::map<std::string, std::uint16_t> schemas_, channels_;
  bool rig_written_ = false;
  Stamp last_rig_stamp_ = 0;
  McapRecordSummary summary_;
};

}  // namespace edgescene::io
