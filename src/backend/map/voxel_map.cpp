#include "backend/map/voxel_map.hpp"

#include <absl/container/flat_hash_map.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace edgescene::map {

// absl::flat_hash_map<key, slot>: 12-byte entries keep the probed table small (see docs/map.md for the
// measurement against tsl::robin_map).
struct VoxelMap::Index {
  absl::flat_hash_map<VoxelKey, Slot> table;
};

VoxelMap::VoxelMap(const VoxelMapOptions& options) : options_(options), index_(std::make_unique<Index>()) {
  if (!(options_.resolution > 0)) throw std::invalid_argument("VoxelMap: resolution must be > 0");
  if (options_.num_classes < 1 || options_.num_classes > 1024)
    throw std::invalid_argument("VoxelMap: num_classes must be in 1..1024");
  if (!(options_.log_prob_floor < 0)) throw std::invalid_argument("VoxelMap: log_prob_floor must be < 0");
  if (!(options_.hit > 0) || !(options_.miss < 0) || !(options_.max_occupancy >= options_.hit) ||
      options_.max_occupancy > 30.f)
    throw std::invalid_argument("VoxelMap: need hit > 0, miss < 0, hit <= max_occupancy <= 30");
  hit_ = static_cast<std::int16_t>(std::lround(options_.hit * 1000.f));
  miss_ = static_cast<std::int16_t>(std::lround(options_.miss * 1000.f));
  max_occ_ = static_cast<std::int16_t>(std::lround(options_.max_occupancy * 1000.f));
  inv_resolution_ = 1.0 / options_.resolution;
  code_scale_ = options_.log_prob_floor / 65535.f;
  const float u = -std::log(static_cast<float>(options_.num_classes));
  uniform_code_ = static_cast<std::uint16_t>(std::lround(std::clamp(u / code_scale_, 0.f, 65535.f)));
}

VoxelMap::~VoxelMap() = default;
VoxelMap::VoxelMap(VoxelMap&&) noexcept = default;
VoxelMap& VoxelMap::operator=(VoxelMap&&) noexcept = default;
VoxelMap::VoxelMap(const VoxelMap& o)
    : options_(o.options_),
      inv_resolution_(o.inv_resolution_),
      code_scale_(o.code_scale_),
      hit_(o.hit_),
      miss_(o.miss_),
      max_occ_(o.max_occ_),
      index_(std::make_unique<Index>(*o.index_)),
      keys_(o.keys_),
      state_(o.state_),
      geom_(o.geom_),
      codes_(o.codes_),
      uniform_code_(o.uniform_code_),
      filter_(o.filter_),
      stale_filter_bits_(o.stale_filter_bits_),
      frame_(o.frame_) {}
VoxelMap& VoxelMap::operator=(const VoxelMap& o) {
  if (this != &o) *this = VoxelMap(o);
  return *this;
}

void VoxelMap::clear() {
  index_->table.clear();
  keys_.clear();
  state_.clear();
  geom_.clear();
  codes_.clear();
  filter_.clear();
  stale_filter_bits_ = 0;
}

void VoxelMap::reserve(std::size_t n) {
  index_->table.reserve(n);
  keys_.reserve(n);
  state_.reserve(n);
  geom_.reserve(n);
  codes_.reserve(n * options_.num_classes);
}

VoxelMap::Slot VoxelMap::find_key(VoxelKey key) const {
  const auto it = index_->table.find(key);
  return it == index_->table.end() ? kNoSlot : it->second;
}

void VoxelMap::prefetch_key(VoxelKey key) const { index_->table.prefetch(key); }

VoxelMap::Slot VoxelMap::find_or_insert_key(VoxelKey key, bool* inserted) {
  const auto [it, fresh] = index_->table.try_emplace(key, static_cast<Slot>(keys_.size()));
  if (inserted) *inserted = fresh;
  if (fresh) {
    keys_.push_back(key);
    state_.emplace_back();
    geom_.emplace_back();
    codes_.resize(codes_.size() + options_.num_classes, uniform_code_);
    const VoxelIndex v = unpack_key(key);
    filter_.set(v.x(), v.y(), v.z());
  }
  return it->second;
}

void VoxelMap::erase(Slot s) {
  const Slot last = static_cast<Slot>(keys_.size() - 1);
  index_->table.erase(keys_[s]);
  if (s != last) {
    keys_[s] = keys_[last];
    state_[s] = state_[last];
    geom_[s] = geom_[last];
    std::copy_n(codes_.begin() + static_cast<std::size_t>(last) * options_.num_classes, options_.num_classes,
                codes_.begin() + static_cast<std::size_t>(s) * options_.num_classes);
    index_->table[keys_[s]] = s;
  }
  keys_.pop_back();
  state_.pop_back();
  geom_.pop_back();
  codes_.resize(codes_.size() - options_.num_classes);
  // Stale filter bits only cost probes; rebuild once they outnumber the live voxels.
  if (++stale_filter_bits_ > std::max<std::size_t>(4096, keys_.size())) rebuild_filter();
}

void VoxelMap::rebuild_filter() {
  filter_.clear();
  for (VoxelKey k : keys_) {
    const VoxelIndex v = unpack_key(k);
    filter_.set(v.x(), v.y(), v.z());
  }
  stale_filter_bits_ = 0;
}

void VoxelMap::log_probs(Slot s, std::span<float> out) const {
  const std::uint16_t* c = codes_.data() + static_cast<std::size_t>(s) * options_.num_classes;
  for (int i = 0; i < options_.num_classes; ++i) out[i] = static_cast<float>(c[i]) * code_scale_;
}

void VoxelMap::set_log_probs(Slot s, std::span<const float> l) {
  std::uint16_t* c = codes_.data() + static_cast<std::size_t>(s) * options_.num_classes;
  const float inv = 1.f / code_scale_;
  for (int i = 0; i < options_.num_classes; ++i) {
    const float x = std::isfinite(l[i]) ? std::clamp(l[i], options_.log_prob_floor, 0.f) : options_.log_prob_floor;
    c[i] = static_cast<std::uint16_t>(x * inv + 0.5f);
  }
}

void VoxelMap::fuse(Slot s, std::span<const float> log_likelihood) {
  // Bayes' rule in log form, inline on the 16-bit codes: decode, add, log-sum-exp, floor, encode.
  // (core/log_prob.hpp's fuse_log_probs does the same on floats; this loop vectorises.)
  const int C = options_.num_classes;
  std::uint16_t* code = codes_.data() + static_cast<std::size_t>(s) * C;
  const float* ll = log_likelihood.data();
  float l[1024];
  float m = -1e30f;
#pragma omp simd reduction(max : m)
  for (int c = 0; c < C; ++c) {
    const float x = ll[c] > -1e30f ? ll[c] : -1e30f;  // NaN and −∞ become "very unlikely"
    l[c] = static_cast<float>(code[c]) * code_scale_ + x;
    m = l[c] > m ? l[c] : m;
  }
  float sum = 0;
#pragma omp simd reduction(+ : sum)
  for (int c = 0; c < C; ++c) sum += fast_exp(l[c] - m);
  const float lse = m + fast_log(sum);
  const float floor = options_.log_prob_floor, inv = 1.f / code_scale_;
  for (int c = 0; c < C; ++c) {
    const float x = l[c] - lse;
    const float y = x < floor ? floor : (x > 0.f ? 0.f : x);
    code[c] = static_cast<std::uint16_t>(y * inv + 0.5f);
  }
  state_[s].flags |= VoxelState::kLabelled;
}

void VoxelMap::reset_semantics(Slot s) {
  std::fill_n(codes_.begin() + static_cast<std::size_t>(s) * options_.num_classes, options_.num_classes, uniform_code_);
  state_[s].flags &= static_cast<std::uint8_t>(~VoxelState::kLabelled);
}

ClassProb VoxelMap::best_class(Slot s) const {
  const auto c = codes(s);
  // Smallest code = largest log-probability.
  const auto it = std::min_element(c.begin(), c.end());
  return {static_cast<int>(it - c.begin()), std::exp(static_cast<float>(*it) * code_scale_)};
}

void VoxelMap::merge_points(Slot s, int n, const Eigen::Vector3f& mean, const float scatter[6]) {
  if (n <= 0) return;
  VoxelState& st = state_[s];
  VoxelGeometry& g = geom_[s];
  // Past the cap the old statistics are down-weighted so that the total weight stays at max_points.
  const int nb = std::min(n, options_.max_points);
  const int na = std::min<int>(st.count, options_.max_points - nb);
  const float wa = st.count > 0 ? static_cast<float>(na) / static_cast<float>(st.count) : 0.f;
  const float wb = static_cast<float>(nb) / static_cast<float>(n);
  const float total = static_cast<float>(na + nb);
  const Eigen::Vector3f d = mean - g.mean;
  const float f = static_cast<float>(na) * static_cast<float>(nb) / total;
  const float dd[6] = {d.x() * d.x(), d.x() * d.y(), d.x() * d.z(), d.y() * d.y(), d.y() * d.z(), d.z() * d.z()};
  for (int k = 0; k < 6; ++k) g.scatter[k] = g.scatter[k] * wa + scatter[k] * wb + dd[k] * f;
  g.mean += d * (static_cast<float>(nb) / total);
  st.count = static_cast<std::uint16_t>(na + nb);
}

void VoxelMap::reset_points(Slot s) {
  geom_[s] = VoxelGeometry{};
  state_[s].count = 0;
}

bool VoxelMap::normal(Slot s, Eigen::Vector3f* n) const {
  if (state_[s].count < 5) return false;
  const float* c = geom_[s].scatter;
  Eigen::Matrix3f m;
  m << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
  es.computeDirect(m);
  const Eigen::Vector3f ev = es.eigenvalues();  // ascending
  // A surface: spread in two directions (not a line or a point), thin in the third (not a blob).
  if (!(ev(2) > 0) || ev(1) < 1e-3f * ev(2) || ev(0) > 0.1f * ev(1)) return false;
  *n = es.eigenvectors().col(0).normalized();
  return n->allFinite();
}

void VoxelMap::set_occupancy_log_odds(Slot s, float l) {
  const float c = std::isfinite(l) ? std::clamp(l * 1000.f, -float(max_occ_), float(max_occ_)) : 0.f;
  state_[s].occupancy = static_cast<std::int16_t>(std::lround(c));
}

void VoxelMap::hit(Slot s) {
  VoxelState& st = state_[s];
  st.occupancy = static_cast<std::int16_t>(std::min<int>(st.occupancy + hit_, max_occ_));
}

bool VoxelMap::miss(Slot s) {
  VoxelState& st = state_[s];
  if (st.prior()) return false;  // prior voxels are never cleared by free space
  const bool was = st.occupancy > 0;
  st.occupancy = static_cast<std::int16_t>(std::max<int>(st.occupancy + miss_, -max_occ_));
  return was && st.occupancy <= 0;
}

std::size_t VoxelMap::memory_bytes() const {
  const auto& t = index_->table;
  const std::size_t table = t.capacity() * (sizeof(std::pair<const VoxelKey, Slot>) + 1);  // slots + ctrl bytes
  return table + keys_.capacity() * sizeof(VoxelKey) + state_.capacity() * sizeof(VoxelState) +
         geom_.capacity() * sizeof(VoxelGeometry) + codes_.capacity() * sizeof(std::uint16_t);
}

}  // namespace edgescene::map
