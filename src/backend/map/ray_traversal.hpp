#pragma once
// 3D voxel traversal (Amanatides & Woo 1987): the voxels a segment passes through, in order.
//
// The paper names 3D Bresenham; Amanatides–Woo visits exactly the voxels the continuous segment
// crosses (6-connected), starting from the true sensor origin instead of its voxel centre, so it does
// not skip the corner voxels that Bresenham's 26-connected lines jump over. The walk is bounded by the
// Manhattan distance between the end voxels: it always terminates, even for degenerate directions.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <algorithm>
#include <limits>
#include <utility>

#include "backend/map/voxel_key.hpp"

namespace edgescene::map {

namespace detail {

/// The state of an Amanatides–Woo walk (per axis: voxel, step direction, voxels left, parameter of
/// the next face and between faces) and its step, shared by traverse_voxels and traverse_tiles.
struct VoxelWalk {
  std::int32_t x, y, z, sx, sy, sz;
  int rx, ry, rz;
  double tx, ty, tz, dx, dy, dz;
  /// Branch-free step along the axis whose face comes first (ties: x, then y, then z). An axis with no
  /// voxels left has t = ∞, so the walk ends exactly in the end voxel even when rounding ties the faces.
  void step() {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const bool cx = tx <= ty && tx <= tz;
    const bool cy = !cx && ty <= tz;
    const bool cz = !cx && !cy;
    x += cx ? sx : 0;
    y += cy ? sy : 0;
    z += cz ? sz : 0;
    rx -= cx;
    ry -= cy;
    rz -= cz;
    tx = rx == 0 ? kInf : tx + (cx ? dx : 0.0);
    ty = ry == 0 ? kInf : ty + (cy ? dy : 0.0);
    tz = rz == 0 ? kInf : tz + (cz ? dz : 0.0);
  }
};

}  // namespace detail

/// Calls visit(x, y, z) for every voxel from the voxel of `from` (included) up to the voxel `to`
/// (excluded), where both are given in voxel units (world / resolution). `visit` returns false to stop.
/// Returns the number of voxels visited.
template <typename Visit>
inline int traverse_voxels(const Eigen::Vector3d& from, const Eigen::Vector3i& to, Visit&& visit) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  detail::VoxelWalk w;
  // floor_to_int: std::floor is a libm call on the x86-64 baseline (no SSE4.1 round).
  w.x = static_cast<std::int32_t>(floor_to_int(from.x())), w.y = static_cast<std::int32_t>(floor_to_int(from.y())),
  w.z = static_cast<std::int32_t>(floor_to_int(from.z()));
  // Per axis: step direction, voxels left to cross, ray parameter of the next boundary and between
  // boundaries (t in [0, 1] from `from` to the centre of the end voxel).
  auto setup = [](double f, std::int32_t v, std::int32_t e, std::int32_t* step, int* rem, double* t_max,
                  double* t_delta) {
    const double d = e + 0.5 - f;
    *rem = std::abs(e - v);
    *step = e > v ? 1 : -1;
    *t_delta = d != 0 ? 1.0 / std::abs(d) : kInf;
    *t_max = *rem == 0 ? kInf : (d > 0 ? (v + 1.0 - f) : (f - v)) * *t_delta;
  };
  setup(from.x(), w.x, to.x(), &w.sx, &w.rx, &w.tx, &w.dx);
  setup(from.y(), w.y, to.y(), &w.sy, &w.ry, &w.ty, &w.dy);
  setup(from.z(), w.z, to.z(), &w.sz, &w.rz, &w.tz, &w.dz);
  const int n = w.rx + w.ry + w.rz;
  for (int i = 0; i < n; ++i) {
    if (!visit(w.x, w.y, w.z)) return i + 1;
    w.step();
  }
  return n;
}

/// The same walk, jumping across empty blocks of 2^Shift voxels: when empty(x >> Shift, y >> Shift,
/// z >> Shift) says the current block holds nothing, the walk moves straight to the first voxel past the
/// block's exit face instead of stepping through it, and `visit` is not called for the voxels skipped.
/// Outside empty blocks it steps and visits like traverse_voxels. The voxels visited are those of
/// traverse_voxels outside the empty blocks, except where rounding breaks a tie between two boundaries
/// differently after a jump (the walk then takes the other of two voxels touching the segment at a
/// corner; measured on 0.2 % of the benchmark rays). Returns the voxels covered, as traverse_voxels counts.
/// The general form: the segment runs from `from` to the point `target` (voxel units) whose voxel is `to`;
/// traverse_skipping(from, to, ...) is this with target = the centre of `to`.
template <int Shift, typename Empty, typename Visit>
inline int traverse_skipping(const Eigen::Vector3d& from, const Eigen::Vector3d& target, const Eigen::Vector3i& to,
                             Empty&& empty, Visit&& visit) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr std::int32_t B = 1 << Shift, M = ~(B - 1);
  std::int32_t v[3] = {static_cast<std::int32_t>(floor_to_int(from.x())),
                       static_cast<std::int32_t>(floor_to_int(from.y())),
                       static_cast<std::int32_t>(floor_to_int(from.z()))};
  const std::int32_t e[3] = {to.x(), to.y(), to.z()};
  std::int32_t step[3];
  int rem[3];
  double t_max[3], t_delta[3], d[3], inv_d[3];
  for (int a = 0; a < 3; ++a) {
    d[a] = target[a] - from[a];
    rem[a] = std::abs(e[a] - v[a]);
    step[a] = e[a] > v[a] ? 1 : -1;
    inv_d[a] = d[a] != 0 ? 1.0 / d[a] : kInf;
    t_delta[a] = std::abs(inv_d[a]);
    t_max[a] = rem[a] == 0 ? kInf : (d[a] > 0 ? (v[a] + 1.0 - from[a]) : (from[a] - v[a])) * t_delta[a];
  }
  const int n = rem[0] + rem[1] + rem[2];
  int i = 0;
  while (i < n) {
    if (empty(v[0] >> Shift, v[1] >> Shift, v[2] >> Shift)) {
      std::int32_t lo[3];
      double t_exit = kInf;
      int ax = -1;
      for (int a = 0; a < 3; ++a) {
        lo[a] = v[a] & M;
        const bool beyond = step[a] > 0 ? e[a] >= lo[a] + B : e[a] < lo[a];
        const double t = ((step[a] > 0 ? lo[a] + B : lo[a]) - from[a]) * inv_d[a];
        if (rem[a] > 0 && beyond && t < t_exit) t_exit = t, ax = a;
      }
      if (ax < 0) return n;
      int moved = 0;
      for (int a = 0; a < 3; ++a) {
        std::int32_t nv;
        if (a == ax)
          nv = step[a] > 0 ? lo[a] + B : lo[a] - 1;
        else if (rem[a] == 0)
          nv = v[a];
        else {
          nv = static_cast<std::int32_t>(floor_to_int(from[a] + t_exit * d[a]));
          nv = step[a] > 0 ? std::clamp(nv, v[a], std::min(lo[a] + B - 1, e[a]))
                           : std::clamp(nv, std::max(lo[a], e[a]), v[a]);
        }
        moved += std::abs(nv - v[a]);
        v[a] = nv;
        rem[a] = std::abs(e[a] - nv);
        t_max[a] = rem[a] == 0 ? kInf : ((step[a] > 0 ? nv + 1.0 : double(nv)) - from[a]) * inv_d[a];
      }
      i += moved;
      continue;
    }
    if (!visit(v[0], v[1], v[2])) return i + 1;
    const bool cx = t_max[0] <= t_max[1] && t_max[0] <= t_max[2], cy = !cx && t_max[1] <= t_max[2], cz = !cx && !cy;
    v[0] += cx ? step[0] : 0;
    v[1] += cy ? step[1] : 0;
    v[2] += cz ? step[2] : 0;
    rem[0] -= cx;
    rem[1] -= cy;
    rem[2] -= cz;
    t_max[0] = rem[0] == 0 ? kInf : t_max[0] + (cx ? t_delta[0] : 0.0);
    t_max[1] = rem[1] == 0 ? kInf : t_max[1] + (cy ? t_delta[1] : 0.0);
    t_max[2] = rem[2] == 0 ? kInf : t_max[2] + (cz ? t_delta[2] : 0.0);
    ++i;
  }
  return n;
}

template <int Shift, typename Empty, typename Visit>
inline int traverse_skipping(const Eigen::Vector3d& from, const Eigen::Vector3i& to, Empty&& empty, Visit&& visit) {
  return traverse_skipping<Shift>(from, to.cast<double>() + Eigen::Vector3d::Constant(0.5), to,
                                  std::forward<Empty>(empty), std::forward<Visit>(visit));
}

/// traverse_voxels' walk that jumps column tiles of 2^Shift × 2^Shift voxels (all heights). On entering
/// a tile it computes where the segment leaves it, from face parameters t = (face − from) / d computed
/// directly (the state at any parameter is known without stepping to it), and when
/// tile_empty(tx, ty, z_lo, z_hi) says nothing is stored at the z levels the walk covers up to there,
/// it moves there at once and restarts its face parameters there. Inside a tile it steps exactly as
/// traverse_voxels (summed parameters, the same tight loop); without a jump it is traverse_voxels bit
/// for bit. After a jump, an exact tie of two faces can break the other way than the running sums
/// would have broken it (both voxels touch the segment at a corner): on the tests' random rays the
/// stored voxels visited are always traverse_voxels'; `bench map` counts the occlusion flags that
/// differ on the hall's structured rays. With t_begin > 0 the walk starts at the segment's parameter
/// t_begin of [0, 1]: the voxels before are not visited (they count as covered). Returns the voxels
/// covered, as traverse_voxels counts them.
template <int Shift, typename TileEmpty, typename Visit>
inline int traverse_tiles(const Eigen::Vector3d& from, const Eigen::Vector3i& to, TileEmpty&& tile_empty, Visit&& visit,
                          double t_begin = 0) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr std::int32_t kLow = ~((std::int32_t{1} << Shift) - 1), kSpan = (std::int32_t{1} << Shift) - 1;
  detail::VoxelWalk w;
  w.x = static_cast<std::int32_t>(floor_to_int(from.x())), w.y = static_cast<std::int32_t>(floor_to_int(from.y())),
  w.z = static_cast<std::int32_t>(floor_to_int(from.z()));
  const std::int32_t ex = to.x(), ey = to.y(), ez = to.z();
  const std::int32_t sx = w.sx = ex > w.x ? 1 : -1, sy = w.sy = ey > w.y ? 1 : -1, sz = w.sz = ez > w.z ? 1 : -1;
  const double fx = from.x(), fy = from.y(), fz = from.z();
  const double dx = ex + 0.5 - fx, dy = ey + 0.5 - fy, dz = ez + 0.5 - fz;  // |d| ≥ 0.5 where the end differs
  const double ix = dx != 0 ? 1.0 / dx : kInf, iy = dy != 0 ? 1.0 / dy : kInf, iz = dz != 0 ? 1.0 / dz : kInf;
  // Parameter of the face between voxel c and c + s: (c + o) / d with o = [s > 0] − f, one expression
  // for steps, jumps and starts, so that they all agree to the last bit.
  const double ox = (sx > 0 ? 1.0 : 0.0) - fx, oy = (sy > 0 ? 1.0 : 0.0) - fy, oz = (sz > 0 ? 1.0 : 0.0) - fz;
  auto face = [](std::int32_t c, double o, double inv) { return (static_cast<double>(c) + o) * inv; };
  w.dx = std::abs(ix), w.dy = std::abs(iy), w.dz = std::abs(iz);  // parameter between faces
  // The voxel along one axis once the walk is about to cross a face at parameter T: faces before T are
  // crossed, one at exactly T only by the axis that wins the tie (x before y before z).
  auto voxel_at = [&face](std::int32_t c0, std::int32_t e, std::int32_t s, double f, double o, double d, double inv,
                          double T, bool wins_tie) {
    if (c0 == e) return c0;
    std::int32_t c = static_cast<std::int32_t>(floor_to_int(std::clamp(f + T * d, -2.0e9, 2.0e9)));
    c = s > 0 ? std::clamp(c, c0, e) : std::clamp(c, e, c0);
    auto crossed = [&](std::int32_t k) {
      const double t = face(k, o, inv);
      return t < T || (wins_tie && t == T);
    };
    if (c != c0 && !crossed(c - s))
      c -= s;  // the estimate is off by at most one voxel (rounding)
    else if (c != e && crossed(c))
      c += s;
    return c;
  };
  w.rx = std::abs(ex - w.x), w.ry = std::abs(ey - w.y), w.rz = std::abs(ez - w.z);
  const int n = w.rx + w.ry + w.rz;
  int i = 0;
  if (t_begin > 0) {
    const std::int32_t nx = voxel_at(w.x, ex, sx, fx, ox, dx, ix, t_begin, false),
                       ny = voxel_at(w.y, ey, sy, fy, oy, dy, iy, t_begin, false),
                       nz = voxel_at(w.z, ez, sz, fz, oz, dz, iz, t_begin, false);
    i = std::abs(nx - w.x) + std::abs(ny - w.y) + std::abs(nz - w.z);
    w.x = nx, w.y = ny, w.z = nz;
    w.rx = std::abs(ex - w.x), w.ry = std::abs(ey - w.y), w.rz = std::abs(ez - w.z);
  }
  w.tx = w.rx == 0 ? kInf : face(w.x, ox, ix), w.ty = w.ry == 0 ? kInf : face(w.y, oy, iy),
  w.tz = w.rz == 0 ? kInf : face(w.z, oz, iz);
  // Per tile: try the jump (outside the stepping loop, which stays traverse_voxels' tight loop).
  auto try_jump = [&]() {
    const std::int32_t lx = w.x & kLow, ly = w.y & kLow, hx = lx + kSpan, hy = ly + kSpan;
    const double tex = (sx > 0 ? ex > hx : ex < lx) ? face(sx > 0 ? hx : lx, ox, ix) : kInf;
    const double tey = (sy > 0 ? ey > hy : ey < ly) ? face(sy > 0 ? hy : ly, oy, iy) : kInf;
    if (tex == kInf && tey == kInf) return false;  // the end voxel is in this tile
    const bool exit_x = tex <= tey;
    const double T = exit_x ? tex : tey;
    const std::int32_t nx = exit_x ? (sx > 0 ? hx : lx) : voxel_at(w.x, ex, sx, fx, ox, dx, ix, T, true);
    const std::int32_t ny = exit_x ? voxel_at(w.y, ey, sy, fy, oy, dy, iy, T, false) : (sy > 0 ? hy : ly);
    const std::int32_t nz = voxel_at(w.z, ez, sz, fz, oz, dz, iz, T, false);
    if (!tile_empty(w.x >> Shift, w.y >> Shift, std::min(w.z, nz), std::max(w.z, nz))) return false;
    // Nothing to visit up to the face: move to the voxel at it, then step across.
    i += std::abs(nx - w.x) + std::abs(ny - w.y) + std::abs(nz - w.z) + 1;
    w.x = nx + (exit_x ? sx : 0), w.y = ny + (exit_x ? 0 : sy), w.z = nz;
    w.rx = std::abs(ex - w.x), w.ry = std::abs(ey - w.y), w.rz = std::abs(ez - w.z);
    w.tx = w.rx == 0 ? kInf : face(w.x, ox, ix);
    w.ty = w.ry == 0 ? kInf : face(w.y, oy, iy);
    w.tz = w.rz == 0 ? kInf : face(w.z, oz, iz);
    return true;
  };
  while (i < n) {
    if (try_jump()) continue;
    const std::int32_t tile_x = w.x >> Shift, tile_y = w.y >> Shift;
    do {  // traverse_voxels' steps, until the walk leaves the tile
      if (!visit(w.x, w.y, w.z)) return i + 1;
      w.step();
      ++i;
    } while (i < n && (w.x >> Shift) == tile_x && (w.y >> Shift) == tile_y);
  }
  return n;
}

}  // namespace edgescene::map
