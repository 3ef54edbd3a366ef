#include "sensor/cloud/semantic_cloud_builder.hpp"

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

}  // namespace

SemanticCloud build_semantic_cloud(const SemanticCloudInput& in, const SemanticCloudOptions& o, SemanticCloudStats* out_stats) {
  if (!in.depth || in.depth->empty() || !in.depth->consistent())
    throw std::invalid_argument("build_semantic_cloud: empty or malformed depth image");
  SemanticCloudStats st;
  const int C = o.num_classes;
  const auto t0 = clock_type::now();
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
  const auto t1 = clock_type::now();
  // On 2 threads the points are split in halves and merged to the single-threaded result (voxel_filter.hpp).
  std::vector<Eigen::Vector3f> pts = cloud::voxel_filter(raw.points, o.voxel, o.threads);
  st.voxels = pts.size();
  const auto t2 = clock_type::now();
  if (o.remove_outliers) {
    cloud::GridKnnStats ks;
    cloud::OutlierFilterOptions oo = o.outliers;
    oo.grid.threads = o.threads;
    const std::vector<std::uint32_t> keep = cloud::statistical_outlier_inliers(pts, oo, &ks);
    st.knn_fallback = ks.fallback;
    st.threads = ks.threads;
    for (std::size_t k = 0; k < keep.size(); ++k) pts[k] = pts[keep[k]];
    pts.resize(keep.size());
  }
  st.inliers = pts.size();
  const auto t3 = clock_type::now();
  // Pixels in colour-image coordinates: the depth K projects into depth pixels, scaled back.
  std::vector<Eigen::Vector2f> px = cloud::project_to_image(pts, in.K);
  if (in.colour_to_depth != 1.0)
    for (auto& p : px) p /= static_cast<float>(in.colour_to_depth);
  std::vector<float> probs;
  std::vector<int> argmax;
  static const ClassLogits kNoLogits;
  cloud::LogitProjectionOptions lo = o.logits;
  lo.threads = o.threads;
  cloud::project_logits(px, in.logits ? *in.logits : kNoLogits, C, probs, argmax, lo);
  const auto t4 = clock_type::now();
  std::optional<cloud::Plane> ground;
  if (in.T_world_camera) {
    ground = cloud::ground_from_extrinsics(*in.T_world_camera, in.floor_z);
  } else {
    st.ransac = true;
    ground = cloud::ransac_ground(pts, o.ransac);
  }
  st.ground_found = ground.has_value();
  std::vector<char> fixed(pts.size(), 0);
  if (ground) {
    const float band = static_cast<float>(o.floor_band);
    const float rest = (1.f - o.floor_confidence) / static_cast<float>(C - 1);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (std::abs(ground->height(pts[i])) >= band) continue;
      fixed[i] = 1;
      ++st.floor;
      float* row = probs.data() + i * C;
      for (int c = 0; c < C; ++c) row[c] = c == semantic::kFloor ? o.floor_confidence : rest;
    }
  }
  const auto t5 = clock_type::now();
  if (in.detections && !in.detections->empty()) {
    cloud::DetectionFusionInput fi;
    fi.points = pts;
    fi.pixels = px;
    fi.seg_argmax = argmax;
    fi.fixed = fixed;
    fi.rad_per_px = 1.0 / std::abs(in.K(1, 1));
    fi.person_class = semantic::kPerson;
    cloud::DetectionFusionOptions fo = o.fusion;
    fo.threads = o.threads;
    const auto fs = cloud::fuse_detections(fi, *in.detections, C, probs, fo);
    st.fused = fs.fused;
    st.cleared = fs.cleared;
  }
  const auto t6 = clock_type::now();
  scope.reset();
  pool.reset();  // joins the helpers
  const auto t7 = clock_type::now();
  SemanticCloud cloud;
  cloud.num_classes = C;
  cloud.points = std::move(pts);
  cloud.probs = std::move(probs);
  st.points_ms = ms_between(t0, t1);
  st.voxel_ms = ms_between(t1, t2);
  st.outlier_ms = ms_between(t2, t3);
  st.project_ms = ms_between(t3, t4);
  st.ground_ms = ms_between(t4, t5);
  st.fusion_ms = ms_between(t5, t6);
  st.total_ms = ms_between(t0, t7);
  if (out_stats) *out_stats = st;
  return cloud;
}

}  // namespace edgescene::sensor
