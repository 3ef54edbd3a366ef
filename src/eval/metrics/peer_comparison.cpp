#include "eval/metrics/peer_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace edgescene::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const Person3D* find_id(const std::vector<Person3D>& persons, int id) {
  for (const Person3D& p : persons)
    if (p.id == id) return &p;
  return nullptr;
}

// Mean pixel distance between a 2D detection and a 3D person's projection (+inf under 3 joints).
double view_cost(const Camera& cam, const Person2D& det, const Person3D& p, double min_conf) {
  double s = 0;
  int n = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!p.joints[j].valid() || det.keypoints[j].conf <= min_conf) continue;
    const auto px = cam.project(p.joints[j].pos);
    if (!px) continue;
    s += (*px - det.keypoints[j].px).norm();
    ++n;
  }
  return n >= 3 ? s / n : std::numeric_limits<double>::infinity();
}

// The track nearest the peer person in most frames.
int match_track(const std::vector<std::vector<Person3D>>& ours, const PeerPerson& peer, double gate) {
  std::map<int, int> votes;
  for (std::size_t f = 0; f < ours.size() && f < peer.frames.size(); ++f) {
    int best = -1;
    double best_d = gate;
    for (const Person3D& p : ours[f]) {
      const double d = p.mean_distance(peer.frames[f]);
      if (d < best_d) best_d = d, best = p.id;
    }
    if (best >= 0) ++votes[best];
  }
  int id = -1, most = 0;
  for (auto [k, n] : votes)
    if (n > most) most = n, id = k;
  return id;
}

// For one view: which 2D detection each peer person is matched to (-1 = none), greedily by cost.
std::vector<int> match_view(const Camera& cam, const PoseView& view, const std::vector<const Person3D*>& peers,
                            const PeerComparisonOptions& o) {
  std::vector<std::tuple<double, int, int>> pairs;
  for (std::size_t q = 0; q < peers.size(); ++q)
    for (std::size_t d = 0; d < view.persons.size(); ++d) {
      if (!peers[q]) continue;
      const double c = view_cost(cam, view.persons[d], *peers[q], o.min_conf);
      if (c < o.view_gate_px) pairs.emplace_back(c, static_cast<int>(q), static_cast<int>(d));
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> out(peers.size(), -1);
  std::vector<char> used(view.persons.size(), 0);
  for (auto [c, q, d] : pairs)
    if (out[q] < 0 && !used[d]) out[q] = d, used[d] = 1;
  return out;
}

}  // namespace

const std::vector<NamedBone>& compared_bones() {
  static const std::vector<NamedBone> b = {
      {"r_thigh", kRHip, kRKnee},           {"l_thigh", kLHip, kLKnee},
      {"r_shank", kRKnee, kRAnkle},         {"l_shank", kLKnee, kLAnkle},
      {"r_upper_arm", kRShoulder, kRElbow}, {"l_upper_arm", kLShoulder, kLElbow},
      {"r_forearm", kRElbow, kRWrist},      {"l_forearm", kLElbow, kLWrist},
      {"hip_width", kLHip, kRHip},          {"shoulder_width", kLShoulder, kRShoulder}};
  return b;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

std::vector<PeerPersonComparison> compare_with_peer(const Rig& rig, const std::vector<std::vector<PoseView>>& frames,
                                                    const std::vector<std::vector<Person3D>>& ours,
                                                    const std::vector<PeerPerson>& peer,
                                                    const PeerComparisonOptions& o) {
  const auto& bones = compared_bones();
  std::vector<PeerPersonComparison> out(peer.size());
  std::vector<std::vector<double>> dist(peer.size()), err_ours(peer.size()), err_peer(peer.size());
  std::vector<std::vector<double>> sum_ours(peer.size(), std::vector<double>(bones.size(), 0)), sum_peer = sum_ours;
  std::vector<std::vector<int>> n_ours(peer.size(), std::vector<int>(bones.size(), 0)), n_peer = n_ours;
  for (std::size_t q = 0; q < peer.size(); ++q) {
    out[q].name = peer[q].name;
    out[q].track_id = match_track(ours, peer[q], o.match_gate_m);
  }
  const std::size_t nf = std::min({frames.size(), ours.size()});
  for (std::size_t f = 0; f < nf; ++f) {
    std::vector<const Person3D*> peers(peer.size(), nullptr), mine(peer.size(), nullptr);
    for (std::size_t q = 0; q < peer.size(); ++q) {
      if (f < peer[q].frames.size() && peer[q].frames[f].num_valid() > 0) peers[q] = &peer[q].frames[f];
      if (peers[q] && out[q].track_id >= 0) mine[q] = find_id(ours[f], out[q].track_id);
    }
    for (std::size_t q = 0; q < peer.size(); ++q) {
      if (!peers[q] || !mine[q]) continue;
      ++out[q].frames_compared;
      for (int j = 0; j < kNumJoints; ++j)
        if (peers[q]->joints[j].valid() && mine[q]->joints[j].valid())
          dist[q].push_back((peers[q]->joints[j].pos - mine[q]->joints[j].pos).norm());
      for (std::size_t b = 0; b < bones.size(); ++b) {
        const auto add = [&](const Person3D& p, double& sum, int& n) {
          if (p.joints[bones[b].a].valid() && p.joints[bones[b].b].valid())
            sum += (p.joints[bones[b].a].pos - p.joints[bones[b].b].pos).norm(), ++n;
        };
        add(*mine[q], sum_ours[q][b], n_ours[q][b]);
        add(*peers[q], sum_peer[q][b], n_peer[q][b]);
      }
    }
    for (const PoseView& view : frames[f]) {
      const Camera* cam = rig.find(view.camera_id);
      if (!cam) continue;
      const std::vector<int> det = match_view(*cam, view, peers, o);
      for (std::size_t q = 0; q < peer.size(); ++q) {
        if (det[q] < 0 || !mine[q]) continue;
        const Person2D& d = view.persons[static_cast<std::size_t>(det[q])];
        for (int j = 0; j < kNumJoints; ++j) {
          if (d.keypoints[j].conf <= o.min_conf || !peers[q]->joints[j].valid() || !mine[q]->joints[j].valid())
            continue;
          const auto a = cam->project(mine[q]->joints[j].pos), b = cam->project(peers[q]->joints[j].pos);
          if (!a || !b) continue;
          err_ours[q].push_back((*a - d.keypoints[j].px).norm());
          err_peer[q].push_back((*b - d.keypoints[j].px).norm());
        }
      }
    }
  }
  for (std::size_t q = 0; q < peer.size(); ++q) {
    out[q].distance_median_m = quantile(dist[q], 0.5);
    out[q].distance_p90_m = quantile(dist[q], 0.9);
    out[q].reprojection_median_ours_px = quantile(err_ours[q], 0.5);
    out[q].reprojection_median_peer_px = quantile(err_peer[q], 0.5);
    out[q].reprojection_samples = static_cast<long>(err_ours[q].size());
    for (std::size_t b = 0; b < bones.size(); ++b)
      out[q].bones.push_back({bones[b].name, n_ours[q][b] ? sum_ours[q][b] / n_ours[q][b] : kNaN,
                              n_peer[q][b] ? sum_peer[q][b] / n_peer[q][b] : kNaN});
  }
  return out;
}

}  // namespace edgescene::eval
