#pragma once
// The ROS 2 messages the MCAP recording carries, as plain structs, their CDR encoders, and each type's
// definition as `ros2msg` schema text (the type's .msg text, then every type it uses, each after a line
// of 80 '=' and `MSG: package/Type`, as ROS 2 bags store them). Definitions as in ROS 2 Humble/Jazzy's
// common_interfaces; field types are written fully qualified. `edgescene_msgs/msg/PoseView` is the
// project's own type for what a sensor sends (docs/interop.md).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/person.hpp"
#include "core/stamp.hpp"

namespace edgescene::io {

using Bytes = std::vector<std::uint8_t>;

struct RosHeader {
  Stamp stamp = 0;  ///< ns → builtin_interfaces/Time {sec, nanosec}
  std::string frame_id;
};

struct RosTransform {  ///< geometry_msgs/TransformStamped
  RosHeader header;
  std::string child_frame_id;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct RosColor {  ///< std_msgs/ColorRGBA, 0..1
  float r = 0, g = 0, b = 0, a = 1;
};

struct RosMarker {  ///< visualization_msgs/Marker (the fields used here; the rest are written empty)
  enum Type : std::int32_t { kSphereList = 7, kLineList = 5, kTextViewFacing = 9 };
  enum Action : std::int32_t { kAdd = 0, kDeleteAll = 3 };
  RosHeader header;
  std::string ns;
  std::int32_t id = 0, type = kSphereList, action = kAdd;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< pose (orientation identity)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  RosColor color;
  std::vector<Eigen::Vector3d> points;
  std::vector<RosColor> colors;  ///< empty or one per point
  std::string text;
};

struct RosPointField {  ///< sensor_msgs/PointField
  enum Datatype : std::uint8_t { kUint32 = 6, kFloat32 = 7 };
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = kFloat32;
  std::uint32_t count = 1;
};

struct RosPointCloud2 {  ///< sensor_msgs/PointCloud2, one row (height 1), little endian
  RosHeader header;
  std::uint32_t width = 0;
  std::vector<RosPointField> fields;
  std::uint32_t point_step = 0;
  Bytes data;
  bool is_dense = true;
};

Bytes encode_tf_message(const std::vector<RosTransform>& transforms);
/// sensor_msgs/CameraInfo of a rig camera: plumb_bob distortion (k1 k2 p1 p2 k3, OpenCV order), K, R = I,
/// P = [K | 0] (the rig describes the raw image; no rectification).
Bytes encode_camera_info(const Camera& camera, const RosHeader& header);
Bytes encode_marker_array(const std::vector<RosMarker>& markers);
Bytes encode_point_cloud2(const RosPointCloud2& cloud);
/// edgescene_msgs/msg/PoseView: a sensor's 2.5D persons as it sent them (header.frame_id = camera id).
Bytes encode_pose_view(const PoseView& view);

struct RosSchema {
  std::string name;  ///< e.g. "tf2_msgs/msg/TFMessage"
  std::string text;  ///< ros2msg definition with its dependencies
};
const RosSchema& tf_message_schema();
const RosSchema& camera_info_schema();
const RosSchema& marker_array_schema();
const RosSchema& point_cloud2_schema();
const RosSchema& pose_view_schema();

}  // namespace edgescene::io
