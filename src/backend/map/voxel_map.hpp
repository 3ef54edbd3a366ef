#pragma once
// The allocentric semantic voxel map (paper §3.3): sparse voxel hashing at 10 cm with, per voxel,
// occupancy (clamped log-odds), a C-class log-probability vector (quantised to 16 bits), a point
// count, mean and scatter of the points, and a prior flag.
//
// Storage is struct-of-arrays over dense slots; a hash table maps the packed voxel key to its slot.
// Free space is not stored: a voxel exists while it is occupied (or prior), and it is erased — losing
// its semantics — when free-space evidence drives its occupancy to ≤ 0 (the paper's "reset when a voxel
// transitions from occupied to free"). Rays therefore only probe, and the OccupancyFilter answers the
// probes of empty space without touching the hash table.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "backend/map/class_fusion.hpp"
#include "backend/map/occupancy_filter.hpp"
#include "backend/map/voxel_key.hpp"
#include "core/log_prob.hpp"
#include "core/semantic_classes.hpp"

namespace edgescene::map {

struct VoxelMapOptions {
  double resolution = 0.10;                     ///< m; paper §3.3 (10 cm voxels)
  int num_classes = semantic::kNumClasses;      ///< paper: 16 classes
  float log_prob_floor = kDefaultLogProbFloor;  ///< core/log_prob.hpp: log(1e-4)
  float hit = 0.85f;                            ///< log-odds per occupied observation; OctoMap default (p 0.7)
  float miss = -0.4f;                           ///< log-odds per free observation; OctoMap default (p 0.4)
  /// Clamp. 1.2 = 3 misses clear a saturated voxel, so a moved chair is gone within 3 map updates (the target;
  /// the hall simulation sees about one free-space ray per voxel and update there). 2.0 needed 5 updates.
  float max_occupancy = 1.2f;
  int max_points = 1000;  ///< docs/reference/original-system.md §4.4: point statistics capped at 1000
};

/// Per-voxel scalars that the integration loops touch.
struct VoxelState {
  std::int16_t occupancy = 0;  ///< clamped log-odds in units of 1/1000 (exact updates); > 0 = occupied
  std::uint32_t stamp = 0;     ///< integration frame that last updated the voxel (per-frame dedupe)
  std::uint32_t scratch = 0;   ///< integration-local row index, valid while stamp == current frame
  std::uint16_t count = 0;     ///< points fused (saturates at max_points)
  std::uint8_t flags = 0;      ///< kPrior | kLabelled
  std::uint8_t spare = 0;
  static constexpr std::uint8_t kPrior = 1, kLabelled = 2;
  bool prior() const { return flags & kPrior; }
};

/// Position statistics of the points in a voxel (world frame).
struct VoxelGeometry {
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  float scatter[6] = {0, 0, 0, 0, 0, 0};  ///< Σ(p−μ)(p−μ)ᵀ: xx xy xz yy yz zz (Welford)
};

struct ClassProb {
  int cls = -1;
  float prob = 0;
};

class VoxelMap {
 public:
  using Slot = std::uint32_t;
  static constexpr Slot kNoSlot = ~Slot{0};

  explicit VoxelMap(const VoxelMapOptions& options = {});
  ~VoxelMap();
  VoxelMap(VoxelMap&&) noexcept;
  VoxelMap& operator=(VoxelMap&&) noexcept;
  VoxelMap(const VoxelMap&);
  VoxelMap& operator=(const VoxelMap&);

  const VoxelMapOptions& options() const { return options_; }
  double resolution() const { return options_.resolution; }
  int num_classes() const { return options_.num_classes; }
  std::size_t size() const { return keys_.size(); }
  bool empty() const { return keys_.empty(); }
  void clear();
  void reserve(std::size_t n);

  VoxelIndex index_of(const Eigen::Vector3d& p) const { return voxel_index(p, inv_resolution_); }
  Eigen::Vector3d center_of(const VoxelIndex& v) const { return voxel_center(v, options_.resolution); }

  Slot find(const VoxelIndex& v) const { return find_key(pack_key(v)); }
  Slot find_key(VoxelKey key) const;
  /// Slot of v, inserting an empty voxel (occupancy 0, uniform semantics) when absent.
  Slot find_or_insert(const VoxelIndex& v, bool* inserted = nullptr) {
    return find_or_insert_key(pack_key(v), inserted);
  }
  Slot find_or_insert_key(VoxelKey key, bool* inserted = nullptr);
  /// Prefetches the hash slot of `key` (a lookup soon after finds it in cache).
  void prefetch_key(VoxelKey key) const;
  /// Removes a voxel. The last slot moves into its place: slot ids above it are not stable.
  void erase(Slot s);

  VoxelKey key(Slot s) const { return keys_[s]; }
  VoxelIndex index(Slot s) const { return unpack_key(keys_[s]); }
  const VoxelState& state(Slot s) const { return state_[s]; }
  VoxelState& state(Slot s) { return state_[s]; }
  const VoxelGeometry& geometry(Slot s) const { return geom_[s]; }
  bool occupied(Slot s) const { return state_[s].occupancy > 0 || state_[s].prior(); }
  float occupancy_log_odds(Slot s) const { return static_cast<float>(state_[s].occupancy) * 1e-3f; }
  /// Sets the log-odds (rounded to 1/1000 and clamped to ±max_occupancy).
  void set_occupancy_log_odds(Slot s, float l);
  /// Occupied voxel at index v (prior voxels count as occupied).
  bool occupied(const VoxelIndex& v) const {
    const Slot s = find(v);
    return s != kNoSlot && occupied(s);
  }
  /// Fast negative test used by ray casting: false means v is certainly not stored.
  bool maybe_stored(std::int32_t x, std::int32_t y, std::int32_t z) const { return filter_.maybe(x, y, z); }
  const OccupancyFilter& filter() const { return filter_; }

  // Semantics.
  void log_probs(Slot s, std::span<float> out) const;
  void set_log_probs(Slot s, std::span<const float> l);
  /// Bayes' rule in log form with the map's floor (core/log_prob.hpp).
  void fuse(Slot s, std::span<const float> log_likelihood);
  /// fuse() with the products of the frame's point likelihoods instead of their logs (any positive scale),
  /// for n voxels at once: slots[i] with its product at a + i·kFusedClasses, num_classes() ==
  /// kFusedClasses. The integration's hot path (class_fusion.hpp).
  void fuse_products(const Slot* slots, const float* a, std::size_t n) {
    fuse_likelihood_products(codes_.data(), slots, a, n, code_scale_, options_.log_prob_floor);
    for (std::size_t i = 0; i < n; ++i) state_[slots[i]].flags |= VoxelState::kLabelled;
  }
  void reset_semantics(Slot s);
  ClassProb best_class(Slot s) const;
  /// Raw 16-bit codes (code·floor/65535 = log-probability): what snapshots store, bit-exact.
  std::span<const std::uint16_t> codes(Slot s) const {
    return {codes_.data() + static_cast<std::size_t>(s) * options_.num_classes,
            static_cast<std::size_t>(options_.num_classes)};
  }
  std::span<std::uint16_t> codes(Slot s) {
    return {codes_.data() + static_cast<std::size_t>(s) * options_.num_classes,
            static_cast<std::size_t>(options_.num_classes)};
  }

  // Geometry.
  void add_point(Slot s, const Eigen::Vector3f& p) {
    VoxelState& st = state_[s];
    VoxelGeometry& g = geom_[s];
    // Welford; capped at max_points, after which it forgets exponentially (a slowly moving surface).
    const int n = std::min<int>(st.count + 1, options_.max_points);
    const Eigen::Vector3f d0 = p - g.mean;
    g.mean += d0 / static_cast<float>(n);
    const Eigen::Vector3f d1 = p - g.mean;
    const float w = n > st.count ? 1.f : 1.f - 1.f / static_cast<float>(n);
    g.scatter[0] = g.scatter[0] * w + d0.x() * d1.x();
    g.scatter[1] = g.scatter[1] * w + d0.x() * d1.y();
    g.scatter[2] = g.scatter[2] * w + d0.x() * d1.z();
    g.scatter[3] = g.scatter[3] * w + d0.y() * d1.y();
    g.scatter[4] = g.scatter[4] * w + d0.y() * d1.z();
    g.scatter[5] = g.scatter[5] * w + d0.z() * d1.z();
    st.count = static_cast<std::uint16_t>(n);
  }
  /// Merges the statistics of n new points (their mean, world frame, and scatter about it) into the
  /// voxel's (Chan et al.'s parallel update), honouring the max_points cap like add_point().
  void merge_points(Slot s, int n, const Eigen::Vector3f& mean, const float scatter[6]);
  void reset_points(Slot s);
  void set_geometry(Slot s, const VoxelGeometry& g) { geom_[s] = g; }
  /// Unit surface normal from the scatter when the points form a surface (≥ 5 points, planar).
  bool normal(Slot s, Eigen::Vector3f* n) const;

  // Occupancy.
  void hit(Slot s);
  /// Applies one free observation; returns true when the voxel left "occupied" (caller erases it).
  bool miss(Slot s);

  /// Bytes allocated per stored voxel: hash table, slot arrays and codes (capacity, growth slack
  /// included). The occupancy filter is a fixed cost on top (filter_bytes()).
  std::size_t memory_bytes() const;
  std::size_t filter_bytes() const { return filter_.memory_bytes(); }
  double bytes_per_voxel() const { return empty() ? 0.0 : double(memory_bytes()) / double(size()); }
  /// Rebuilds the occupancy filter from the stored voxels (drops stale bits of erased voxels).
  void rebuild_filter();

  /// Monotone integration frame counter (per-frame dedupe via VoxelState::stamp).
  std::uint32_t next_frame() { return ++frame_; }
  std::uint32_t frame() const { return frame_; }
  void set_frame(std::uint32_t f) { frame_ = f; }

 private:
  struct Index;  // the hash table (absl::flat_hash_map), kept out of this header
  VoxelMapOptions options_;
  double inv_resolution_ = 10.0;
  float code_scale_ = 0;                           ///< log-prob per code unit (floor / 65535)
  std::int16_t hit_ = 0, miss_ = 0, max_occ_ = 0;  ///< occupancy options in 1/1000 log-odds
  std::unique_ptr<Index> index_;
  std::vector<VoxelKey> keys_;
  std::vector<VoxelState> state_;
  std::vector<VoxelGeometry> geom_;
  std::vector<std::uint16_t> codes_;
  std::uint16_t uniform_code_ = 0;
  OccupancyFilter filter_;
  std::size_t stale_filter_bits_ = 0;
  std::uint32_t frame_ = 0;
};

}  // namespace edgescene::map
