#include "backend/map/ray_bundle.hpp"

#include <Eigen/Geometry>  // cross()
#include <cmath>

namespace edgescene::map {

bool RayBundle::build(const Eigen::Vector3d& origin, std::span<const VoxelIndex> endpoints, const Options& options) {
  rays_.clear();
  cell_start_.clear();
  nu_ = nv_ = 0;
  reach2_ = 0;
  reach_ = 0;
  cos_min_ = 1;
  // An origin beyond ±2^30 voxels is far outside the key range (its points would have been dropped).
  if (endpoints.empty() || !origin.allFinite() || origin.cwiseAbs().maxCoeff() > 1073741824.0) return false;
  base_ = VoxelIndex(static_cast<std::int32_t>(floor_to_int(origin.x())),
                     static_cast<std::int32_t>(floor_to_int(origin.y())),
                     static_cast<std::int32_t>(floor_to_int(origin.z())));
  const Eigen::Vector3d o = origin - base_.cast<double>();
  o_ = o.cast<float>();
  // Directions relative to the origin, in double (endpoints may be far from the origin in absolute terms).
  auto dir = [&](const VoxelIndex& e) {
    return ((e - base_).cast<double>() + Eigen::Vector3d::Constant(0.5) - o).eval();
  };
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const VoxelIndex& e : endpoints) {
    const Eigen::Vector3d d = dir(e);
    const double n = d.norm();
    if (n > 0) mean += d / n;
  }
  if (!(mean.norm() > 1e-9)) return false;
  const Eigen::Vector3d axis = mean.normalized();
  // Any unit vector not parallel to the axis gives the projection plane's basis.
  const Eigen::Vector3d helper = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d eu = axis.cross(helper).normalized(), ev = axis.cross(eu);
  axis_ = axis.cast<float>(), eu_ = eu.cast<float>(), ev_ = ev.cast<float>();

  // Project every ray; all must lie within acos(min_cos) of the axis.
  std::vector<Eigen::Vector2f>& proj = proj_;
  proj.resize(endpoints.size());
  Eigen::Vector2f pmin = Eigen::Vector2f::Constant(1e30f), pmax = Eigen::Vector2f::Constant(-1e30f);
  rays_.resize(endpoints.size());
  for (std::size_t i = 0; i < endpoints.size(); ++i) {
    const Eigen::Vector3d d = dir(endpoints[i]);
    const double s = d.dot(axis), n = d.norm();
    if (!(s > options.min_cos * n)) {
      rays_.clear();
      return false;
    }
    // (A ray of zero length, an endpoint centre at the origin, fails this test too: the frame is walked.)
    proj[i] = Eigen::Vector2f(static_cast<float>(d.dot(eu) / s), static_cast<float>(d.dot(ev) / s));
    pmin = pmin.cwiseMin(proj[i]);
    pmax = pmax.cwiseMax(proj[i]);
    const Eigen::Vector3f df = d.cast<float>();
    auto inv = [](float c) { return c != 0.f ? 1.f / c : std::copysign(1e30f, c); };
    rays_[i] = Ray{inv(df.x()), inv(df.y()), inv(df.z()), static_cast<std::uint32_t>(i)};
    reach2_ = std::max(reach2_, static_cast<float>(d.squaredNorm()));
    cos_min_ = std::min(cos_min_, static_cast<float>(s / n));
  }
  cos_min_ = cos_min_ * 0.999f - 1e-4f;  // a margin for rounding: the cone test may only be conservative
  reach_ = static_cast<std::int64_t>(std::sqrt(reach2_)) + 3;
  // Grid over the projected directions with about rays_per_cell rays per cell, square cells.
  const float w = std::max(pmax.x() - pmin.x(), 1e-6f), h = std::max(pmax.y() - pmin.y(), 1e-6f);
  const float cells = std::max(1.f, static_cast<float>(endpoints.size()) / std::max(options.rays_per_cell, 0.1f));
  const float side = std::sqrt(w * h / cells);
  nu_ = std::clamp(static_cast<int>(std::ceil(w / side)), 1, 4096);
  nv_ = std::clamp(static_cast<int>(std::ceil(h / side)), 1, 4096);
  u0_ = pmin.x(), v0_ = pmin.y();
  su_ = static_cast<float>(nu_) / w, sv_ = static_cast<float>(nv_) / h;
  // Counting sort of the rays by cell.
  cell_of_.resize(endpoints.size());
  cell_start_.assign(static_cast<std::size_t>(nu_) * nv_ + 1, 0);
  for (std::size_t i = 0; i < endpoints.size(); ++i) {
    const int cu = std::clamp(static_cast<int>((proj[i].x() - u0_) * su_), 0, nu_ - 1);
    const int cv = std::clamp(static_cast<int>((proj[i].y() - v0_) * sv_), 0, nv_ - 1);
    cell_of_[i] = static_cast<std::uint32_t>(cv * nu_ + cu);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  sorted_.resize(rays_.size());
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < rays_.size(); ++i) sorted_[fill_[cell_of_[i]]++] = rays_[i];
  rays_.swap(sorted_);
  return true;
}

}  // namespace edgescene::map
