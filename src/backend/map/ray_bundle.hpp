#pragma once
// The free-space rays of one frame, bucketed by direction, answering "which rays cross this voxel".
//
// Free space only ever changes stored voxels (free space itself is not stored), so a frame's free-space
// update is: for every stored voxel in view, is it crossed by a ray that does not end in it? Walking
// every ray answers that at a cost of rays × length (≈ 530 k voxel steps for one 848×480 frame), almost
// all of it through empty air. Asked the other way round — per stored voxel, test the few rays whose
// direction falls into the voxel's projected footprint — the cost is stored voxels in view × rays per
// footprint, and the answer is the same set: a ray crosses a voxel (the segment meets its open box)
// exactly when the Amanatides–Woo walk of that ray visits it, up to exact ties on faces or edges
// (measure zero). Test: RayBundle.CrossingsAreTheVoxelsTheWalksVisit.
//
// Rays go from one origin to the centres of their endpoint voxels, in voxel units (world / resolution),
// as traverse_voxels walks them. Directions are projected centrally onto the plane normal to their
// mean direction, and binned in a grid of about `rays_per_cell` rays per cell.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "backend/map/voxel_key.hpp"

namespace edgescene::map {

class RayBundle {
 public:
  struct Options {
    float rays_per_cell = 2.f;  ///< grid density (not tuned)
    /// Every ray must make an angle of at most acos(min_cos) with the bundle's mean direction (the central
    /// projection needs a half-space). 0.1 = 84°: any camera up to 168° field of view.
    float min_cos = 0.1f;
  };

  /// Builds the bundle of rays from `origin` to the centres of `endpoints`. Returns false (and the bundle
  /// is empty) when there are no rays or their directions do not fit one projection (a panoramic cloud);
  /// the caller then walks the rays instead.
  bool build(const Eigen::Vector3d& origin, std::span<const VoxelIndex> endpoints, const Options& options);
  bool build(const Eigen::Vector3d& origin, std::span<const VoxelIndex> endpoints) {
    return build(origin, endpoints, Options{});
  }

  std::size_t size() const { return rays_.size(); }
  bool empty() const { return rays_.empty(); }
  /// The voxel containing the origin: every walk starts there, so it is crossed by every ray not ending in it.
  const VoxelIndex& origin_voxel() const { return base_; }

  /// False when no ray can reach voxel v (farther than the longest ray along some axis): the cheap
  /// rejection of for_each_crossing, inline, for scans over many voxels out of reach.
  bool may_reach(const VoxelIndex& v) const {
    const Eigen::Vector3i rel = v - base_;
    return !rays_.empty() && std::abs(std::int64_t{rel.x()}) <= reach_ && std::abs(std::int64_t{rel.y()}) <= reach_ &&
           std::abs(std::int64_t{rel.z()}) <= reach_;
  }

  /// Calls visit(i) with the endpoint number i (into the span given to build) of each ray that crosses
  /// voxel v and does not end in it; stops early when visit returns false. Returns the number of
  /// ray–box tests made (the cost).
  template <typename Visit>
  std::size_t for_each_crossing(const VoxelIndex& v, Visit&& visit) const;

 private:
  struct Ray {
    float ix, iy, iz;        ///< 1 / direction per axis (±1e30 for a zero component)
    std::uint32_t endpoint;  ///< number of the endpoint voxel in build()'s span
  };
  std::vector<Ray> rays_;                  ///< sorted by cell
  std::vector<std::uint32_t> cell_start_;  ///< rays of cell c: [cell_start_[c], cell_start_[c + 1])
  // Scratch of build(), kept so that a frame allocates nothing once the sizes have been seen.
  std::vector<std::uint32_t> cell_of_, fill_;
  std::vector<Eigen::Vector2f> proj_;
  std::vector<Ray> sorted_;
  VoxelIndex base_ = VoxelIndex::Zero();         ///< floor(origin): all coordinates below are relative to it
  Eigen::Vector3f o_ = Eigen::Vector3f::Zero();  ///< origin − base_, in [0, 1)³
  Eigen::Vector3f axis_, eu_, ev_;               ///< mean direction and the projection plane's basis
  float u0_ = 0, v0_ = 0, su_ = 0, sv_ = 0;      ///< cell = floor((p − p0) · s), p = (d·eu, d·ev) / (d·axis)
  int nu_ = 0, nv_ = 0;
  float reach2_ = 0;        ///< squared length of the longest ray
  float cos_min_ = 1;       ///< smallest cosine between a ray and the axis
  std::int64_t reach_ = 0;  ///< the longest ray in whole voxels, plus a margin for the box
};

template <typename Visit>
std::size_t RayBundle::for_each_crossing(const VoxelIndex& v, Visit&& visit) const {
  if (rays_.empty()) return 0;
  // Reject by distance first: a voxel farther than the longest ray (in voxel units, with the box's
  // diagonal) is reached by none. Integers first, so that far voxels cannot overflow the floats.
  if (!may_reach(v)) return 0;
  const Eigen::Vector3i rel = v - base_;
  const Eigen::Vector3f lo = rel.cast<float>() - o_;  // box [lo, lo + 1] relative to the origin
  const Eigen::Vector3f near = lo.cwiseMax(Eigen::Vector3f::Zero()).cwiseMin(lo + Eigen::Vector3f::Ones());
  if (near.squaredNorm() > reach2_) return 0;
  // Central projection of the 8 corners: from the dot products of the lowest corner and the axis steps.
  int cu0 = 0, cu1 = nu_ - 1, cv0 = 0, cv1 = nv_ - 1;
  const bool origin_box = rel == Eigen::Vector3i::Zero();
  {
    const float s0 = lo.dot(axis_), a0 = lo.dot(eu_), b0 = lo.dot(ev_);
    float smin = 1e30f, smax = -1e30f, umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f;
    for (int k = 0; k < 8; ++k) {
      const float s = s0 + (k & 1 ? axis_.x() : 0.f) + (k & 2 ? axis_.y() : 0.f) + (k & 4 ? axis_.z() : 0.f);
      const float a = a0 + (k & 1 ? eu_.x() : 0.f) + (k & 2 ? eu_.y() : 0.f) + (k & 4 ? eu_.z() : 0.f);
      const float b = b0 + (k & 1 ? ev_.x() : 0.f) + (k & 2 ? ev_.y() : 0.f) + (k & 4 ? ev_.z() : 0.f);
      smin = std::min(smin, s);
      smax = std::max(smax, s);
      const float inv = 1.f / std::max(s, 1e-6f);
      umin = std::min(umin, a * inv), umax = std::max(umax, a * inv);
      vmin = std::min(vmin, b * inv), vmax = std::max(vmax, b * inv);
    }
    // Outside the cone of the rays' directions: every point p of a ray has p·axis ≥ cos_min·|p|, so a
    // box whose largest p·axis is below cos_min times its nearest distance is reached by none (voxels
    // beside and behind the sensor).
    if (!origin_box && smax < cos_min_ * std::sqrt(near.squaredNorm())) return 0;
    // A box reaching the plane through the origin has an unbounded footprint: every ray is tested
    // (only the few voxels next to the origin pass the cone test above).
    if (smin > 1e-3f && !origin_box) {
      const auto cell = [](float p, float p0, float sc, int n) {
        const float c = (p - p0) * sc;
        return c < 0.f ? -1 : (c >= static_cast<float>(n) ? n : static_cast<int>(c));
      };
      // A margin for rounding: a ray binned in double may sit just outside the float footprint.
      constexpr float kMargin = 1e-4f;
      cu0 = std::max(cell(umin - kMargin, u0_, su_, nu_), 0),
      cu1 = std::min(cell(umax + kMargin, u0_, su_, nu_), nu_ - 1);
      cv0 = std::max(cell(vmin - kMargin, v0_, sv_, nv_), 0),
      cv1 = std::min(cell(vmax + kMargin, v0_, sv_, nv_), nv_ - 1);
      if (cu0 > cu1 || cv0 > cv1) return 0;  // outside every ray's direction
    }
  }
  std::size_t tests = 0;
  const Eigen::Vector3f hi = lo + Eigen::Vector3f::Ones();
  for (int cv = cv0; cv <= cv1; ++cv) {
    const std::uint32_t* start = cell_start_.data() + static_cast<std::size_t>(cv) * nu_;
    const Ray* r = rays_.data() + start[cu0];
    const Ray* const end = rays_.data() + start[cu1 + 1];
    tests += static_cast<std::size_t>(end - r);
    for (; r != end; ++r) {
      // Slab test of the segment o + t·d, t ∈ [0, 1], against the box (relative coordinates: o = 0).
      const float x0 = lo.x() * r->ix, x1 = hi.x() * r->ix;
      const float y0 = lo.y() * r->iy, y1 = hi.y() * r->iy;
      const float z0 = lo.z() * r->iz, z1 = hi.z() * r->iz;
      const float t_in = std::max(std::max(std::min(x0, x1), std::min(y0, y1)), std::max(std::min(z0, z1), 0.f));
      const float t_out = std::min(std::min(std::max(x0, x1), std::max(y0, y1)), std::max(z0, z1));
      // Crossed with positive length, and left before t = 1: the ray's own endpoint voxel (which holds
      // t = 1, the centre) is not crossed. The origin's voxel is crossed by every ray that leaves it.
      const bool crossed = origin_box ? t_out < 1.f : (t_in < t_out && t_out < 1.f);
      if (crossed && !visit(r->endpoint)) return tests;
    }
  }
  return tests;
}

}  // namespace edgescene::map
