// ros2msg schema texts of the recorded types (ROS 2 Humble/Jazzy common_interfaces), comments left out.
#include <initializer_list>
#include <string>

#include "io/ros2_messages.hpp"

namespace edgescene::io {
namespace {

struct Definition {
  const char* name;  // package/Type, as `MSG:` lines name it
  const char* text;
};

constexpr Definition kTime{"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"};
constexpr Definition kDuration{"builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n"};
constexpr Definition kHeader{"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"};
constexpr Definition kColor{"std_msgs/ColorRGBA", "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n"};
constexpr Definition kVector3{"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"};
constexpr Definition kPoint{"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"};
constexpr Definition kQuaternion{"geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"};
constexpr Definition kPose{"geometry_msgs/Pose",
                           "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"};
constexpr Definition kTransform{"geometry_msgs/Transform",
                                "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"};
constexpr Definition kTransformStamped{
    "geometry_msgs/TransformStamped",
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"};
constexpr Definition kRegionOfInterest{
    "sensor_msgs/RegionOfInterest", "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n"};
constexpr Definition kCompressedImage{"sensor_msgs/CompressedImage",
                                      "std_msgs/Header header\nstring format\nuint8[] data\n"};
constexpr Definition kUvCoordinate{"visualization_msgs/UVCoordinate", "float32 u\nfloat32 v\n"};
constexpr Definition kMeshFile{"visualization_msgs/MeshFile", "string filename\nuint8[] data\n"};
constexpr Definition kMarker{
    "visualization_msgs/Marker",
    "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\n"
    "int32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\n"
    "int32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
    "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n"
    "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n"
    "bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n"
    "sensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\nstring text\n"
    "string mesh_resource\nvisualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n"};
constexpr Definition kPointField{
    "sensor_msgs/PointField",
    "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\n"
    "uint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n"};
constexpr Definition kKeypoint{
    "edgescene_msgs/Keypoint2D",
    "float32 x\nfloat32 y\nfloat32 confidence\nfloat32[4] covariance\nfloat32 depth\nfloat32 depth_sigma\n"
    "bool occluded\n"};
constexpr Definition kPerson2D{
    "edgescene_msgs/Person2D",
    "int32 track_id\nfloat32 score\nfloat32[4] box\nedgescene_msgs/Keypoint2D[] keypoints\n"};

RosSchema make(const char* name, const char* text, std::initializer_list<Definition> deps) {
  RosSchema s{name, text};
  for (const Definition& d : deps) {
    s.text += std::string(80, '=') + "\nMSG: " + d.name + "\n" + d.text;
  }
  return s;
}

}  // namespace

const RosSchema& tf_message_schema() {
  static const RosSchema s = make("tf2_msgs/msg/TFMessage", "geometry_msgs/TransformStamped[] transforms\n",
                                  {kTransformStamped, kHeader, kTime, kTransform, kVector3, kQuaternion});
  return s;
}

const RosSchema& camera_info_schema() {
  static const RosSchema s =
      make("sensor_msgs/msg/CameraInfo",
           "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\nfloat64[9] k\n"
           "float64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nsensor_msgs/RegionOfInterest roi\n",
           {kHeader, kTime, kRegionOfInterest});
  return s;
}

const RosSchema& marker_array_schema() {
  static const RosSchema s = make("visualization_msgs/msg/MarkerArray", "visualization_msgs/Marker[] markers\n",
                                  {kMarker, kHeader, kTime, kPose, kPoint, kQuaternion, kVector3, kColor, kDuration,
                                   kCompressedImage, kUvCoordinate, kMeshFile});
  return s;
}

const RosSchema& point_cloud2_schema() {
  static const RosSchema s =
      make("sensor_msgs/msg/PointCloud2",
           "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\n"
           "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
           {kHeader, kTime, kPointField});
  return s;
}

const RosSchema& pose_view_schema() {
  static const RosSchema s = make("edgescene_msgs/msg/PoseView",
                                  "std_msgs/Header header\nfloat32 feedback_delay\nedgescene_msgs/Person2D[] persons\n",
                                  {kHeader, kTime, kPerson2D, kKeypoint});
  return s;
}

}  // namespace edgescene::io
