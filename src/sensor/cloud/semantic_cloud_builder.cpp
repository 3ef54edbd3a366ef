#include "sensor/cloud/semantic_cloud_builder.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "sensor/cloud/parallel.hpp"

namespace edgescene::sensor {
namespace {

using clock_type = std::chrono::steady_clock;
double ms_between(clock_type::time_point a, clock_type::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Keeps the points the statistical outlier filter lets through, in order.
void remove_outliers(std::vector<Eigen::Vector3f>& pts, const SemanticCloudOptions& o, SemanticCloudStats& st) {
  cloud::GridKnnStats ks;
  cloud::OutlierFilterOptions oo = o.outliers;
  oo.grid.threads = o.threads;
  const std::vector<std::uint32_t> keep = cloud::statistical_outlier_inliers(pts, oo, &ks);
  st.knn_fallback = ks.fallback;
  st.threads = ks.threads;
  for (std::size_t k = 0; k < keep.size(); ++k) pts[k] = pts[keep[k]];
  pts.resize(keep.size());
}

// The points' pixels in colour-image coordinates and their class probabilities from the logits.
struct ProjectedPoints {
  std::vector<Eigen::Vector2f> pixels;
  std::vector<float> probs;  ///< points × C
  std::vector<int> argmax;   ///< per point: the segmentation's class
};
ProjectedPoints project_points(const SemanticCloudInput& in, const std::vector<Eigen::Vector3f>& pts,
                               const SemanticCloudOptions& o) {
  ProjectedPoints r;
  // The depth K projects into depth pixels, scaled back to colour pixels.
  r.pixels = cloud::project_to_image(pts, in.K);
  if (in.colour_to_depth != 1.0)
    for (auto& p : r.pixels) p /= static_cast<float>(in.colour_to_depth);
  static const ClassLogits kNoLogits;
  cloud::LogitProjectionOptions lo = o.logits;
  lo.threads = o.threads;
  cloud::project_logits(r.pixels, in.logits ? *in.logits : kNoLogits, o.num_classes, r.probs, r.argmax, lo);
  return r;
}

// Points within floor_band of the ground plane (from the extrinsics, else RANSAC) get the floor
// distribution and are fixed for the detection fusion; returns the per-point fixed flags.
std::vector<char> label_floor(const SemanticCloudInput& in, const std::vector<Eigen::Vector3f>& pts,
                              const SemanticCloudOptions& o, std::vector<float>& probs, SemanticCloudStats& st) {
  const int C = o.num_classes;
  std::optional<cloud::Plane> ground;
  if (in.T_world_camera) {
    ground = cloud::ground_from_extrinsics(*in.T_world_camera, in.floor_z);
  } else {
    st.ransac = true;
    ground = cloud::ransac_ground(pts, o.ransac);
  }
  st.ground_found = ground.has_value();
  std::vector<char> fixed(pts.size(), 0);
  if (!ground) return fixed;
  const float band = static_cast<float>(o.floor_band);
  const float rest = (1.f - o.floor_confidence) / static_cast<float>(C - 1);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (std::abs(ground->height(pts[i])) >= band) continue;
    fixed[i] = 1;
    ++st.floor;
    float* row = probs.data() + i * C;
    for (int c = 0; c < C; ++c) row[c] = c == semantic::kFloor ? o.floor_confidence : rest;
  }
  return fixed;
}

// The detection boxes fused into the probabilities of the points they cover.
void fuse_boxes(const SemanticCloudInput& in, const std::vector<Eigen::Vector3f>& pts, ProjectedPoints& projected,
                const std::vector<char>& fixed, const SemanticCloudOptions& o, SemanticCloudStats& st) {
  cloud::DetectionFusionInput fi;
  fi.points = pts;
  fi.pixels = projected.pixels;
  fi.seg_argmax = projected.argmax;
  fi.fixed = fixed;
  fi.rad_per_px = 1.0 / std::abs(in.K(1, 1));
  fi.person_class = semantic::kPerson;
  cloud::DetectionFusionOptions fo = o.fusion;
  fo.threads = o.threads;
  const auto fs = cloud::fuse_detections(fi, *in.detections, o.num_classes, projected.probs, fo);
  st.fused = fs.fused;
  st.cleared = fs.cleared;
}

}  // namespace

SemanticCloud build_semantic_cloud(const SemanticCloudInput& in, const SemanticCloudOptions& o,
                                   SemanticCloudStats* out_stats) {
  if (!in.depth || in.depth->empty() || !in.depth->consistent())
    throw std::invalid_argument("build_semantic_cloud: empty or malformed depth image");
  SemanticCloudStats st;
  std::array<clock_type::time_point, 8> t;  // stage boundaries
  t[0] = clock_type::now();
  // One pool of helper threads for every stage of this call (parallel.hpp: a thread start per stage
  // cost more than some stages' second half). Its start is timed with the first stage and its join
  // with the total.
  const int threads = cloud::thread_count(o.threads, std::size_t(1) << 20);
  std::unique_ptr<cloud::SlicePool> pool;
  if (threads > 1) pool = std::make_unique<cloud::SlicePool>(threads - 1);
  std::optional<cloud::SlicePool::Scope> scope(std::in_place, pool.get());
  cloud::DepthPointsOptions dopt = o.depth;
  dopt.threads = o.threads;
  cloud::DepthPoints raw = cloud::depth_to_points(*in.depth, in.K, dopt);
  st.pixels = in.depth->data.size();
  st.invalid_depth = raw.invalid;
  st.points = raw.points.size();
  t[1] = clock_type::now();
  // On 2 threads the points are split in halves and merged to the single-threaded result (voxel_filter.hpp).
  std::vector<Eigen::Vector3f> pts = cloud::voxel_filter(raw.points, o.voxel, o.threads);
  st.voxels = pts.size();
  t[2] = clock_type::now();
  if (o.remove_outliers) remove_outliers(pts, o, st);
  st.inliers = pts.size();
  t[3] = clock_type::now();
  ProjectedPoints projected = project_points(in, pts, o);
  t[4] = clock_type::now();
  const std::vector<char> fixed = label_floor(in, pts, o, projected.probs, st);
  t[5] = clock_type::now();
  if (in.detections && !in.detections->empty()) fuse_boxes(in, pts, projected, fixed, o, st);
  t[6] = clock_type::now();
  scope.reset();
  pool.reset();  // joins the helpers
  t[7] = clock_type::now();
  SemanticCloud cloud;
  cloud.num_classes = o.num_classes;
  cloud.points = std::move(pts);
  cloud.probs = std::move(projected.probs);
  st.points_ms = ms_between(t[0], t[1]);
  st.voxel_ms = ms_between(t[1], t[2]);
  st.outlier_ms = ms_between(t[2], t[3]);
  st.project_ms = ms_between(t[3], t[4]);
  st.ground_ms = ms_between(t[4], t[5]);
  st.fusion_ms = ms_between(t[5], t[6]);
  st.total_ms = ms_between(t[0], t[7]);
  if (out_stats) *out_stats = st;
  return cloud;
}

}  // namespace edgescene::sensor
