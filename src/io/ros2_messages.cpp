#include "io/ros2_messages.hpp"

#include "io/cdr_writer.hpp"

namespace edgescene::io {
namespace {

void put_time(CdrWriter& w, Stamp ns) {  // builtin_interfaces/Time: floor seconds, nanoseconds in [0, 1e9)
  std::int64_t sec = ns / 1'000'000'000, rem = ns % 1'000'000'000;
  if (rem < 0) rem += 1'000'000'000, --sec;
  w.i32(static_cast<std::int32_t>(sec));
  w.u32(static_cast<std::uint32_t>(rem));
}

void put_header(CdrWriter& w, const RosHeader& h) {
  put_time(w, h.stamp);
  w.string(h.frame_id);
}

void put_xyz(CdrWriter& w, const Eigen::Vector3d& v) {
  w.f64(v.x());
  w.f64(v.y());
  w.f64(v.z());
}

void put_quaternion(CdrWriter& w, const Eigen::Quaterniond& q) {
  w.f64(q.x());
  w.f64(q.y());
  w.f64(q.z());
  w.f64(q.w());
}

void put_color(CdrWriter& w, const RosColor& c) {
  w.f32(c.r);
  w.f32(c.g);
  w.f32(c.b);
  w.f32(c.a);
}

void put_marker(CdrWriter& w, const RosMarker& m) {
  put_header(w, m.header);
  w.string(m.ns);
  w.i32(m.id);
  w.i32(m.type);
  w.i32(m.action);
  put_xyz(w, m.position);
  put_quaternion(w, Eigen::Quaterniond::Identity());
  put_xyz(w, m.scale);
  put_color(w, m.color);
  w.i32(0);  // lifetime: forever (each array opens with DELETEALL)
  w.u32(0);
  w.boolean(false);  // frame_locked
  w.sequence_size(m.points.size());
  for (const auto& p : m.points) put_xyz(w, p);
  w.sequence_size(m.colors.size());
  for (const auto& c : m.colors) put_color(w, c);
  w.string("");       // texture_resource
  put_header(w, {});  // texture: sensor_msgs/CompressedImage, empty
  w.string("");
  w.sequence_size(0);
  w.sequence_size(0);  // uv_coordinates
  w.string(m.text);
  w.string("");  // mesh_resource
  w.string("");  // mesh_file: empty
  w.sequence_size(0);
  w.boolean(false);  // mesh_use_embedded_materials
}

}  // namespace

Bytes encode_tf_message(const std::vector<RosTransform>& transforms) {
  CdrWriter w;
  w.sequence_size(transforms.size());
  for (const RosTransform& t : transforms) {
    put_header(w, t.header);
    w.string(t.child_frame_id);
    put_xyz(w, t.translation);
    put_quaternion(w, t.rotation);
  }
  return w.take();
}

Bytes encode_camera_info(const Camera& camera, const RosHeader& header) {
  CdrWriter w;
  put_header(w, header);
  w.u32(static_cast<std::uint32_t>(camera.image_size.y()));
  w.u32(static_cast<std::uint32_t>(camera.image_size.x()));
  w.string("plumb_bob");
  const Distortion& d = camera.distortion;
  w.sequence_size(5);
  for (double v : {d.k1, d.k2, d.p1, d.p2, d.k3}) w.f64(v);
  const Eigen::Matrix3d& K = camera.K();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w.f64(K(r, c));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w.f64(r == c ? 1.0 : 0.0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) w.f64(c < 3 ? K(r, c) : 0.0);
  w.u32(0);  // binning_x, binning_y
  w.u32(0);
  for (int i = 0; i < 4; ++i) w.u32(0);  // roi: the full image
  w.boolean(false);
  return w.take();
}

Bytes encode_marker_array(const std::vector<RosMarker>& markers) {
  CdrWriter w;
  w.sequence_size(markers.size());
  for (const RosMarker& m : markers) put_marker(w, m);
  return w.take();
}

Bytes encode_point_cloud2(const RosPointCloud2& cloud) {
  CdrWriter w;
  put_header(w, cloud.header);
  w.u32(1);  // height: unordered
  w.u32(cloud.width);
  w.sequence_size(cloud.fields.size());
  for (const RosPointField& f : cloud.fields) {
    w.string(f.name);
    w.u32(f.offset);
    w.u8(f.datatype);
    w.u32(f.count);
  }
  w.boolean(false);  // is_bigendian
  w.u32(cloud.point_step);
  w.u32(cloud.point_step * cloud.width);  // row_step
  w.byte_sequence(cloud.data);
  w.boolean(cloud.is_dense);
  return w.take();
}

Bytes encode_pose_view(const PoseView& view) {
  CdrWriter w;
  put_header(w, {view.stamp, view.camera_id});
  w.f32(static_cast<float>(view.feedback_delay));
  w.sequence_size(view.persons.size());
  for (const Person2D& p : view.persons) {
    w.i32(p.track_id);
    w.f32(static_cast<float>(p.score));
    for (int i = 0; i < 4; ++i) w.f32(static_cast<float>(p.box[i]));
    w.sequence_size(p.keypoints.size());
    for (const Keypoint2D& k : p.keypoints) {
      w.f32(static_cast<float>(k.px.x()));
      w.f32(static_cast<float>(k.px.y()));
      w.f32(static_cast<float>(k.conf));
      for (int i = 0; i < 4; ++i) w.f32(static_cast<float>(k.cov(i / 2, i % 2)));
      w.f32(static_cast<float>(k.depth));
      w.f32(static_cast<float>(k.depth_sigma));
      w.boolean(k.occluded);
    }
  }
  return w.take();
}

}  // namespace edgescene::io
