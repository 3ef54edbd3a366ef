#include "backend/pose3d/association.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <tuple>

#include "backend/pose3d/simd_clones.hpp"
#include "core/hungarian.hpp"

namespace edgescene::pose3d {

namespace {

constexpr double kInfeasible = 1e6;

std::optional<Eigen::Vector2d> transfer(const EpipolarGeometry& g, int a, int b, const Eigen::Vector2d& xa, double z) {
  const Eigen::Vector3d Xb = g.R(a, b) * Eigen::Vector3d(xa.x() * z, xa.y() * z, z) + g.t(a, b);
  if (Xb.z() < 1e-3) return std::nullopt;
  return Eigen::Vector2d(Xb.head<2>() / Xb.z());
}

// Factor ≥ 0 that scales the epipolar distance of x_b to the line of x_a by how far x_b lies along the
// line from where x_a's measured depth projects (the paper's depth-constrained segment). `outside` is
// set when the foot of x_b on the line lies beyond either end of the projected interval
// [z − max(0.5, σ), z + max(0.5, σ)]: the paper discards such correspondences, which the factor alone
// cannot do when the epipolar distance itself is near zero.
double depth_factor(const EpipolarGeometry& g, int a, int b, const PreparedJoint& ja, const Eigen::Vector2d& xb,
                    const AssociationOptions& o, bool* outside) {
  *outside = false;
  const double half = std::max(o.depth_min_halfwidth, ja.depth_sigma);
  const auto pz = transfer(g, a, b, ja.xn, ja.depth);
  const auto pmax = transfer(g, a, b, ja.xn, ja.depth + half);
  const auto pmin = transfer(g, a, b, ja.xn, std::max(0.05, ja.depth - half));
  if (!pz || !pmax || !pmin) return 1.0;
  const Eigen::Vector3d l = g.E(a, b) * ja.xn.homogeneous();
  const double n2 = l.head<2>().squaredNorm();
  if (n2 < 1e-24) return 1.0;
  const Eigen::Vector2d foot = xb - (xb.homogeneous().dot(l) / n2) * l.head<2>();
  const double ell2 = (*pz - foot).squaredNorm();
  const double sigma2 = 2 * ((*pmax - *pz).squaredNorm() + (*pmin - *pz).squaredNorm());
  if (sigma2 < 1e-18) return 1.0;
  auto beyond = [&](const Eigen::Vector2d& end) {
    const Eigen::Vector2d seg = end - *pz;
    const double len2 = seg.squaredNorm();
    return len2 > 1e-18 && (foot - *pz).dot(seg) > len2;
  };
  *outside = beyond(*pmax) || beyond(*pmin);
  return std::min(o.depth_factor_max, o.depth_factor_scale * std::exp(ell2 / (2 * sigma2)));
}

using JointRow = Eigen::Array<double, 1, kNumJoints>;
using JointCols = Eigen::Matrix<double, 3, kNumJoints, Eigen::RowMajor>;  // rows: x, y, w over joints (SIMD-friendly)

// One detection in structure-of-arrays form: homogeneous normalised coordinates (zero columns for
// joints below the confidence threshold) and the 0/1 mask of usable joints. Built once per
// association call, it lets the per-pair costs run as vectorised column operations.
struct DetectionSoa {
  JointCols xh = JointCols::Zero();
  JointRow mask = JointRow::Zero();
  bool has_depth = false;
};

DetectionSoa to_soa(const PreparedPerson& p, const AssociationOptions& o) {
  DetectionSoa s;
  for (int j = 0; j < kNumJoints; ++j) {
    if (p.joints[j].conf < o.min_joint_conf) continue;
    s.xh.col(j) = p.joints[j].xn.homogeneous();
    s.mask[j] = 1;
    s.has_depth = s.has_depth || p.joints[j].depth > 0;
  }
  return s;
}

// Epipolar lines of one detection's joints in another view, normalised so that |l·x| is the
// point-to-line distance; zero columns where a joint is unusable or at the epipole. Computed once
// per (detection, other camera) instead of once per compared pair (docs/pose.md).
using LineSet = JointCols;

// The reference form, for detections with a joint at the epipole or a non-finite coordinate.
LineSet lines_in_scalar(const Eigen::Matrix3d& E, const DetectionSoa& p) {
  LineSet l;
  for (int j = 0; j < kNumJoints; ++j) {
    const double x = p.xh(0, j), y = p.xh(1, j), w = p.xh(2, j);
    const double a = E(0, 0) * x + E(0, 1) * y + E(0, 2) * w;
    const double b = E(1, 0) * x + E(1, 1) * y + E(1, 2) * w;
    const double c = E(2, 0) * x + E(2, 1) * y + E(2, 2) * w;
    const double n = std::sqrt(a * a + b * b);
    const double s = n > 1e-12 ? p.mask[j] / n : 0.0;  // at the epipole: no constraint
    l(0, j) = a * s;
    l(1, j) = b * s;
    l(2, j) = c * s;
  }
  return l;
}

// The same, vectorised: std::sqrt's errno path and the branch kept GCC from vectorising the loop
// above, so the square roots go through Eigen (no errno) between two branch-free loops that GCC
// vectorises; element by element the same IEEE operations. An unusable joint has a zero column, so
// its norm is 0 and mask / (norm + 1 − mask) = 0 as above; a usable one divides by the norm itself.
// Where a usable joint's norm is ≤ 1e-12 (or not finite) the two could differ: the reference form then.
ES_AVX2_CLONES void lines_in(const EpipolarGeometry& g, int from_cam, int to_cam, const DetectionSoa& p, LineSet* out) {
  const Eigen::Matrix3d& E = g.E(from_cam, to_cam);
  const double e00 = E(0, 0), e01 = E(0, 1), e02 = E(0, 2), e10 = E(1, 0), e11 = E(1, 1), e12 = E(1, 2), e20 = E(2, 0),
               e21 = E(2, 1), e22 = E(2, 2);
  LineSet& l = *out;
  JointRow n2;
  for (int j = 0; j < kNumJoints; ++j) {
    const double x = p.xh(0, j), y = p.xh(1, j), w = p.xh(2, j);
    const double a = e00 * x + e01 * y + e02 * w, b = e10 * x + e11 * y + e12 * w;
    l(0, j) = a;
    l(1, j) = b;
    l(2, j) = e20 * x + e21 * y + e22 * w;
    n2[j] = a * a + b * b;
  }
  const JointRow den = n2.sqrt() + (1 - p.mask);
  if (!(den.minCoeff() > 1e-12) || !std::isfinite((den * 0).sum())) {
    l = lines_in_scalar(E, p);
    return;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const double s = p.mask[j] / den[j];
    l(0, j) *= s;
    l(1, j) *= s;
    l(2, j) *= s;
  }
}

// |l_j · x_j| for every joint.
ES_INLINE_INTO_CLONES JointRow line_distances(const LineSet& l, const JointCols& x) {
  JointRow d;
  for (int j = 0; j < kNumJoints; ++j) d[j] = std::abs(l(0, j) * x(0, j) + l(1, j) * x(1, j) + l(2, j) * x(2, j));
  return d;
}

// Mean symmetric epipolar distance between detection a (camera ca) and b (camera cb) over their
// shared joints, given a's lines in view b and b's lines in view a; −1 if they share none.
ES_AVX2_CLONES double pair_cost(const EpipolarGeometry& g, int ca, const PreparedPerson& pa, const DetectionSoa& sa,
                                const LineSet& a_in_b, int cb, const PreparedPerson& pb, const DetectionSoa& sb,
                                const LineSet& b_in_a, const AssociationOptions& o) {
  const JointRow m = sa.mask * sb.mask;
  const double n = m.sum();
  if (n <= 0) return -1;
  JointRow d1 = line_distances(a_in_b, sb.xh);
  JointRow d2 = line_distances(b_in_a, sa.xh);
  if (o.use_depth && (sa.has_depth || sb.has_depth)) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (m[j] == 0) continue;
      const PreparedJoint& ja = pa.joints[j];
      const PreparedJoint& jb = pb.joints[j];
      bool out = false;
      if (ja.depth > 0) {
        d1[j] *= depth_factor(g, ca, cb, ja, jb.xn, o, &out);
        if (out) d1[j] = std::max(d1[j], 2 * o.max_epipolar);
      }
      if (jb.depth > 0) {
        d2[j] *= depth_factor(g, cb, ca, jb, ja.xn, o, &out);
        if (out) d2[j] = std::max(d2[j], 2 * o.max_epipolar);
      }
    }
  }
  return 0.5 * ((d1 + d2) * m).sum() / n;
}

// One-sided mean distance of b's joints to a's epipolar lines (no depth factor): a cheap first test.
ES_INLINE_INTO_CLONES double one_sided_cost(const DetectionSoa& sa, const LineSet& a_in_b, const DetectionSoa& sb) {
  const JointRow m = sa.mask * sb.mask;
  const double n = m.sum();
  return n > 0 ? (line_distances(a_in_b, sb.xh) * m).sum() / n : -1;
}

// The observations a hypothesis is compared through: its best-scored ones, bounding the cost per
// pair at many cameras.
void compared_observations(const Hypothesis& hyp, const std::vector<PreparedView>& views, int max_obs,
                           std::vector<std::pair<int, int>>& obs) {
  obs.assign(hyp.observations.begin(), hyp.observations.end());
  if (static_cast<int>(obs.size()) > max_obs) {
    std::partial_sort(obs.begin(), obs.begin() + max_obs, obs.end(), [&](auto& x, auto& y) {
      return views[x.first].persons[x.second].score > views[y.first].persons[y.second].score;
    });
    obs.resize(max_obs);
  }
}

// A hypothesis's compared observations kept up to date as its observations are added, instead of
// copied and partially sorted again for every view and hypothesis: while no two of its observations'
// scores are equal, the best-scored ones and their order are unique, so this is compared_observations'
// list; after a tie (or a score that is not finite) it falls back to compared_observations.
class ComparedObservations {
 public:
  explicit ComparedObservations(int max_obs) : max_(max_obs), fallback_(max_obs <= 0) {
    if (!fallback_) top_.reserve(static_cast<std::size_t>(max_obs) + 1);
  }
  /// After `ob` was appended to the hypothesis's observations.
  void add(std::pair<int, int> ob, const std::vector<PreparedView>& views) {
    if (fallback_) return;
    const auto score = [&](const std::pair<int, int>& x) { return views[x.first].persons[x.second].score; };
    const double s = score(ob);
    fallback_ = !std::isfinite(s);
    for (const auto& t : top_) fallback_ = fallback_ || score(t) == s;
    if (fallback_) return;
    if (static_cast<int>(top_.size()) < max_) {
      top_.push_back(ob);  // all observations, in their order, while there are at most max_
      return;
    }
    if (!full_) {  // the first time there are more: sorted by descending score from now on
      top_.push_back(ob);
      std::sort(top_.begin(), top_.end(), [&](auto& x, auto& y) { return score(x) > score(y); });
      top_.pop_back();
      full_ = true;
      return;
    }
    if (!(s > score(top_.back()))) return;
    auto at = top_.begin();
    while (score(*at) > s) ++at;
    top_.insert(at, ob);
    top_.pop_back();
  }
  const std::vector<std::pair<int, int>>& get(const Hypothesis& hyp, const std::vector<PreparedView>& views,
                                              std::vector<std::pair<int, int>>& buffer) const {
    if (!fallback_) return top_;
    compared_observations(hyp, views, max_, buffer);
    return buffer;
  }

 private:
  int max_;
  bool fallback_;
  bool full_ = false;  ///< more than max_ observations were added: top_ is sorted
  std::vector<std::pair<int, int>> top_;
};

// Combines per-observation costs into the hypothesis cost and the veto (docs/reference/original-system.md §4.1).
struct CostAccumulator {
  double n, total = 0, votes = 0;
  int compared = 0;
  explicit CostAccumulator(std::size_t count) : n(static_cast<double>(count)) {}
  void add(double c, double obs_score, const AssociationOptions& o) {
    if (c < 0) {  // no shared joints: this observation cannot support the match
      votes += 1.0 / n;
      return;
    }
    total += c;
    ++compared;
    if (c > o.max_epipolar && (obs_score > o.veto_min_score || n == 1)) votes += 1.0 / n;
  }
  double finish(bool* veto) const {
    *veto = compared == 0 || votes > 1.0 - 1.0 / (2 * n);
    return compared ? total / compared : kInfeasible;
  }
};

using Feasibility = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

// Each detection's hypothesis (det_to_hyp, -1: none) from the H × D costs: the Hungarian assignment
// where hypotheses compete for a detection or a detection for hypotheses, else every feasible pair.
void assign_detections(const Eigen::MatrixXd& C, const Feasibility& feasible, std::vector<int>* det_to_hyp) {
  const auto H = C.rows(), D = C.cols();
  bool contested = false;
  for (int h = 0; h < H && !contested; ++h) contested = feasible.row(h).count() > 1;
  for (int d = 0; d < D && !contested; ++d) contested = feasible.col(d).count() > 1;
  if (contested) {
    const std::vector<int> a = solve_assignment(C);
    for (int h = 0; h < H; ++h)
      if (a[h] >= 0 && feasible(h, a[h])) (*det_to_hyp)[a[h]] = h;
    return;
  }
  for (int h = 0; h < H; ++h)
    for (int d = 0; d < D; ++d)
      if (feasible(h, d)) (*det_to_hyp)[d] = h;
}

}  // namespace

double association_cost(const Hypothesis& hyp, const std::vector<PreparedView>& views, int dv, int det,
                        const EpipolarGeometry& geometry, const AssociationOptions& o, bool* veto) {
  const PreparedPerson& pd = views[dv].persons[det];
  const DetectionSoa sd = to_soa(pd, o);
  const int cd = views[dv].camera;
  std::vector<std::pair<int, int>> obs;
  compared_observations(hyp, views, o.max_cost_observations, obs);
  CostAccumulator acc(obs.size());
  for (const auto& [v, p] : obs) {
    const PreparedPerson& po = views[v].persons[p];
    const DetectionSoa so = to_soa(po, o);
    const int co = views[v].camera;
    LineSet o_in_d, d_in_o;
    lines_in(geometry, co, cd, so, &o_in_d);
    lines_in(geometry, cd, co, sd, &d_in_o);
    acc.add(pair_cost(geometry, co, po, so, o_in_d, cd, pd, sd, d_in_o, o), po.score, o);
  }
  return acc.finish(veto);
}

ES_AVX2_CLONES std::vector<Hypothesis> associate(const std::vector<PreparedView>& views,
                                                 const EpipolarGeometry& geometry, const AssociationOptions& o) {
  std::vector<Hypothesis> hyps;
  std::vector<ComparedObservations> compared;  // one per hypothesis
  std::vector<std::vector<DetectionSoa>> soa(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    soa[v].reserve(views[v].persons.size());
    for (const auto& p : views[v].persons) soa[v].push_back(to_soa(p, o));
  }
  // Buffers reused across cameras and hypotheses (no allocation in the inner loops).
  std::vector<std::pair<int, int>> obs_buffer;
  std::vector<LineSet> obs_lines, det_lines;
  std::vector<int> det_line_index;
  std::vector<int> det_to_hyp;
  Eigen::MatrixXd C;
  Feasibility feasible;
  for (int v = 0; v < static_cast<int>(views.size()); ++v) {
    const int D = static_cast<int>(views[v].persons.size());
    if (D == 0) continue;
    const int H = static_cast<int>(hyps.size());
    det_to_hyp.assign(D, -1);
    if (H > 0) {
      const int cv = views[v].camera;
      C.resize(H, D);  // every entry is written below; no reallocation while H · D stays the same
      feasible.resize(H, D);
      // Lines of this view's detections in other cameras, computed on first use.
      const int ncam = geometry.size();
      det_line_index.assign(static_cast<std::size_t>(D) * ncam, -1);
      det_lines.clear();
      for (int h = 0; h < H; ++h) {
        const std::vector<std::pair<int, int>>& obs = compared[h].get(hyps[h], views, obs_buffer);
        // The first observation's lines serve the early test of every detection; the others are
        // needed only once some detection passes it.
        obs_lines.clear();
        auto obs_line = [&](std::size_t k) -> const LineSet& {
          while (obs_lines.size() <= k) {
            const auto [ov, op] = obs[obs_lines.size()];
            lines_in(geometry, views[ov].camera, cv, soa[ov][op], &obs_lines.emplace_back());
          }
          return obs_lines[k];
        };
        for (int d = 0; d < D; ++d) {
          const PreparedPerson& pd = views[v].persons[d];
          // Most pairs are different persons: if the lines of the two best-scored observations
          // miss this detection grossly, the pair is infeasible without computing the rest. Two
          // viewpoints' lines cross only near the true joint, so few wrong pairs pass both.
          bool rejected = false;
          for (std::size_t k = 0; k < std::min<std::size_t>(2, obs.size()) && !rejected; ++k) {
            const double c = one_sided_cost(soa[obs[k].first][obs[k].second], obs_line(k), soa[v][d]);
            rejected = c < 0 || c > o.early_reject_factor * o.max_epipolar;
          }
          if (rejected) {
            feasible(h, d) = false;
            C(h, d) = kInfeasible;
            continue;
          }
          CostAccumulator acc(obs.size());
          for (std::size_t k = 0; k < obs.size(); ++k) {
            const auto [ov, op] = obs[k];
            const int co = views[ov].camera;
            int& li = det_line_index[static_cast<std::size_t>(d) * ncam + co];
            if (li < 0) {
              li = static_cast<int>(det_lines.size());
              lines_in(geometry, cv, co, soa[v][d], &det_lines.emplace_back());
            }
            const PreparedPerson& po = views[ov].persons[op];
            acc.add(pair_cost(geometry, co, po, soa[ov][op], obs_line(k), cv, pd, soa[v][d], det_lines[li], o),
                    po.score, o);
          }
          bool veto = false;
          const double c = acc.finish(&veto);
          feasible(h, d) = !veto && c < o.max_epipolar;
          C(h, d) = feasible(h, d) ? c : kInfeasible;
        }
      }
      assign_detections(C, feasible, &det_to_hyp);
    }
    for (int d = 0; d < D; ++d) {
      if (det_to_hyp[d] >= 0) {
        hyps[det_to_hyp[d]].observations.emplace_back(v, d);
        compared[det_to_hyp[d]].add({v, d}, views);
      } else {
        hyps.push_back(Hypothesis{{{v, d}}});
        hyps.back().observations.reserve(views.size() - v);  // at most one observation per view
        compared.emplace_back(o.max_cost_observations).add({v, d}, views);
      }
    }
  }
  return hyps;
}

}  // namespace edgescene::pose3d
