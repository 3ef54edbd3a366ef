// Acceptance: real RGB-D frames (ICL-NUIM living room, slambook Kinect) through the
// CompositeSegmenter and the semantic cloud chain, with the extrinsics from the sequence's poses,
// label their floor points floor. The true floor plane is fitted to each frame's own depth
// independently of the labels.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>

#include "core/log_prob.hpp"
#include "core/semantic_classes.hpp"
#include "eval/datasets/rgbd_floor_calibration.hpp"
#include "eval/datasets/rgbd_sequence.hpp"
#include "sensor/cloud/ground_plane.hpp"
#include "sensor/cloud/semantic_cloud_builder.hpp"
#include "sensor/composite_segmenter.hpp"
#include "test_data.hpp"

namespace edgescene::sensor {
namespace {

struct FloorQuality {
  int frames_with_floor = 0;
  std::size_t near = 0, near_floor = 0;        // points within 3 cm of the true plane, and those labelled floor
  std::size_t labelled = 0, labelled_off = 0;  // points labelled floor, and those > 10 cm off the plane
  std::size_t points = 0;
  double recall() const { return near ? double(near_floor) / near : 0; }
  double false_rate() const { return labelled ? double(labelled_off) / labelled : 0; }
};

// z = a x + b y + c through the points within `band` of the current plane (world', z up).
Eigen::Vector3d fit_floor(const std::vector<Eigen::Vector3d>& pts, std::size_t* inliers) {
  Eigen::Vector3d abc(0, 0, 0);
  for (double band : {0.10, 0.03, 0.03}) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const auto& p : pts) {
      if (std::abs(p.z() - (abc[0] * p.x() + abc[1] * p.y() + abc[2])) > band) continue;
      const Eigen::Vector3d r(p.x(), p.y(), 1);
      A += r * r.transpose();
      rhs += r * p.z();
      ++n;
    }
    *inliers = n;
    if (n < 500) return abc;
    abc = A.ldlt().solve(rhs);
  }
  return abc;
}

FloorQuality run_sequence(const std::filesystem::path& dir, bool ground_plane, const char* name) {
  const eval::RgbdSequence seq = eval::open_rgbd_sequence(dir);
  // The sensor's extrinsics: the sequence's poses after the one-time floor calibration (world z up, floor z = 0).
  const Eigen::Isometry3d align = eval::calibrate_floor(seq).align;
  const auto& I = seq.intrinsics;
  Eigen::Matrix3d K;
  K << I.fx, 0, I.cx, 0, I.fy, I.cy, 0, 0, 1;
  FloorQuality q;
  for (std::size_t f = 0; f < seq.depth_files.size(); ++f) {
    const eval::DepthImage raw = eval::read_depth_image(seq.depth_files[f]);
    DepthImage depth(raw.width, raw.height, 1);
    for (std::size_t i = 0; i < raw.raw.size(); ++i) depth.data[i] = static_cast<float>(raw.raw[i] * I.depth_scale);
    const Eigen::Isometry3d T = align * seq.T_world_camera[f];
    // The true floor of this frame, from its own depth.
    std::vector<Eigen::Vector3d> world;
    for (int v = 0; v < depth.height; v += 2)
      for (int u = 0; u < depth.width; u += 2) {
        const double z = depth.at(u, v);
        if (z > 0.3) world.push_back(T * Eigen::Vector3d((u - I.cx) / I.fx * z, (v - I.cy) / I.fy * z, z));
      }
    std::size_t floor_px = 0;
    const Eigen::Vector3d abc = fit_floor(world, &floor_px);
    SensorFrame frame;
    frame.depth = depth;
    CompositeSegmenter seg(K, T);
    const ClassLogits logits = seg.segment(frame, {});
    SemanticCloudInput in;
    in.depth = &depth;
    in.K = K;
    in.logits = &logits;
    in.T_world_camera = T;
    SemanticCloudOptions options;
    if (!ground_plane) options.floor_band = 0;  // the segmenter alone: no floor override from the plane
    const SemanticCloud c = build_semantic_cloud(in, options);
    if (floor_px < 500) continue;  // this view shows no floor
    ++q.frames_with_floor;
    const double norm = std::sqrt(abc[0] * abc[0] + abc[1] * abc[1] + 1);
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d p = T * c.points[i].cast<double>();
      const double dist = std::abs(p.z() - (abc[0] * p.x() + abc[1] * p.y() + abc[2])) / norm;
      const bool floor = argmax(c.class_probs(i)) == semantic::kFloor;
      ++q.points;
      if (dist < 0.03) ++q.near, q.near_floor += floor;
      if (floor) ++q.labelled, q.labelled_off += dist > 0.10;
    }
  }
  std::printf(
      "[ measured ] %s (%s): %d frames with floor, %zu points, %zu within 3 cm of the floor: %.1f %% labelled floor; "
      "%zu labelled floor, %.1f %% of them > 10 cm off the floor\n",
      name, ground_plane ? "chain with ground plane" : "segmenter alone", q.frames_with_floor, q.points, q.near,
      100 * q.recall(), q.labelled, 100 * q.false_rate());
  return q;
}

TEST(RgbdFloor, IclNuimFloorPointsAreLabelledFloor) {
  ES_REQUIRE_DATA(dir, "rgbd/icl-nuim-slambook");
  const FloorQuality chain = run_sequence(dir, true, "ICL-NUIM");
  ASSERT_GE(chain.frames_with_floor, 1);
  EXPECT_GE(chain.recall(), 0.90);
  EXPECT_LE(chain.false_rate(), 0.10);
  const FloorQuality alone = run_sequence(dir, false, "ICL-NUIM");
  EXPECT_GE(alone.recall(), 0.80);
  EXPECT_LE(alone.false_rate(), 0.10);
}

TEST(RgbdFloor, KinectFloorPointsAreLabelledFloor) {
  ES_REQUIRE_DATA(dir, "rgbd/kinect-slambook");
  const FloorQuality chain = run_sequence(dir, true, "Kinect");
  ASSERT_GE(chain.frames_with_floor, 1);
  EXPECT_GE(chain.recall(), 0.90);
  EXPECT_LE(chain.false_rate(), 0.10);
  const FloorQuality alone = run_sequence(dir, false, "Kinect");
  EXPECT_GE(alone.recall(), 0.60);
  EXPECT_LE(alone.false_rate(), 0.10);
}

TEST(RgbdFloor, OneKinectFrameGivesThePosedSequencesFloor) {
  // A sensor without extrinsics calibrates from its own floor (floor_from_depth, one frame); the
  // reference is the floor of the posed sequence (calibrate_floor pools all 5 frames).
  ES_REQUIRE_DATA(dir, "rgbd/kinect-slambook");
  const eval::RgbdSequence seq = eval::open_rgbd_sequence(dir);
  const Eigen::Isometry3d align = eval::calibrate_floor(seq).align;
  const auto& I = seq.intrinsics;
  Eigen::Matrix3d K;
  K << I.fx, 0, I.cx, 0, I.fy, I.cy, 0, 0, 1;
  double worst_deg = 0, worst_m = 0;
  for (std::size_t f = 0; f < seq.depth_files.size(); ++f) {
    const eval::DepthImage raw = eval::read_depth_image(seq.depth_files[f]);
    DepthImage depth(raw.width, raw.height, 1);
    for (std::size_t i = 0; i < raw.raw.size(); ++i) depth.data[i] = static_cast<float>(raw.raw[i] * I.depth_scale);
    const cloud::Plane ref = cloud::ground_from_extrinsics(align * seq.T_world_camera[f]);
    const auto found = cloud::floor_from_depth(depth, K);
    ASSERT_TRUE(found) << "frame " << f;
    worst_deg = std::max(worst_deg, std::acos(std::min(1.0, double(found->n.dot(ref.n)))) * 180 / M_PI);
    worst_m = std::max(worst_m, double(std::abs(found->d - ref.d)));
  }
  std::printf("[ measured ] Kinect, floor of one frame against the posed floor: worst %.2f deg, %.3f m camera height\n",
              worst_deg, worst_m);
  EXPECT_LT(worst_deg, 2.5);  // measured 1.8°
  EXPECT_LT(worst_m, 0.06);   // measured 0.039 m
}

}  // namespace
}  // namespace edgescene::sensor
