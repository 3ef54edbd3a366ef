#include "eval/metrics/shelf_pcp.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

namespace edgescene::eval {

namespace {

constexpr std::array<std::pair<int, int>, kShelfParts> kParts = {{
    {0, 1},
    {1, 2},
    {3, 4},
    {4, 5},
    {6, 7},
    {7, 8},
    {9, 10},
    {10, 11},
    {12, 13},
    {-1, 12},
}};
constexpr std::array<const char*, kShelfParts> kPartNames = {"r_lower_leg", "r_upper_leg", "l_upper_leg", "l_lower_leg",
                                                             "r_lower_arm", "r_upper_arm", "l_upper_arm", "l_lower_arm",
                                                             "head",        "torso"};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// End point of a part: a joint, or for -1 the hip midpoint (needs both hips).
std::optional<Eigen::Vector3d> end_point(const ShelfPose& p, int index) {
  if (index >= 0) return p.valid[index] ? std::optional<Eigen::Vector3d>(p.joints.col(index)) : std::nullopt;
  if (!p.valid[2] || !p.valid[3]) return std::nullopt;
  return Eigen::Vector3d((p.joints.col(2) + p.joints.col(3)) / 2);
}

}  // namespace

const std::array<std::pair<int, int>, kShelfParts>& shelf_parts() { return kParts; }
const char* shelf_part_name(int part) { return part >= 0 && part < kShelfParts ? kPartNames[part] : "?"; }

const std::vector<PartGroup>& shelf_part_groups() {
  static const std::vector<PartGroup> groups = {
      {"head", {8}},          {"torso", {9}},         {"upper_arms", {5, 6}},
      {"lower_arms", {4, 7}}, {"upper_legs", {1, 2}}, {"lower_legs", {0, 3}},
  };
  return groups;
}

int ActorPcp::correct() const {
  int n = 0;
  for (int c : part_correct) n += c;
  return n;
}
double ActorPcp::pcp() const { return frames ? 100.0 * correct() / (kShelfParts * frames) : kNaN; }
double ActorPcp::part_pcp(int part) const { return frames ? 100.0 * part_correct[part] / frames : kNaN; }
double ActorPcp::group_pcp(const PartGroup& g) const {
  if (!frames || g.parts.empty()) return kNaN;
  int n = 0;
  for (int p : g.parts) n += part_correct[p];
  return 100.0 * n / (frames * static_cast<double>(g.parts.size()));
}
double ActorPcp::mpjpe_mm() const { return mpjpe_joints ? 1000.0 * mpjpe_sum_m / mpjpe_joints : kNaN; }

const ActorPcp* ShelfPcpResult::find(int id) const {
  for (const auto& a : actors)
    if (a.id == id) return &a;
  return nullptr;
}

double shelf_mean_distance(const ShelfPose& a, const ShelfPose& b) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < kShelfJoints; ++j) {
    if (!a.valid[j] || !b.valid[j]) continue;
    sum += (a.joints.col(j) - b.joints.col(j)).norm();
    ++n;
  }
  return n ? sum / n : std::numeric_limits<double>::infinity();
}

int nearest_prediction(const ShelfPose& gt, const std::vector<ShelfPose>& pred) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pred.size(); ++i) {
    const double d = shelf_mean_distance(gt, pred[i]);
    if (d < best_d) {  // strict: the first of equal candidates wins, as argmin does
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::array<PartScore, kShelfParts> score_parts(const ShelfPose& gt, const ShelfPose& pred, double alpha,
                                               PartTest test) {
  std::array<PartScore, kShelfParts> scores;
  for (int k = 0; k < kShelfParts; ++k) {
    scores[k].part = k;
    const auto [ia, ib] = kParts[k];
    const auto ga = end_point(gt, ia), gb = end_point(gt, ib);
    const auto pa = end_point(pred, ia), pb = end_point(pred, ib);
    if (!ga || !gb || !pa || !pb) continue;
    scores[k].limit_m = alpha * (*ga - *gb).norm();
    const double ea = (*pa - *ga).norm(), eb = (*pb - *gb).norm();
    scores[k].error_m = test == PartTest::kAverage ? (ea + eb) / 2 : std::max(ea, eb);
  }
  return scores;
}

std::array<bool, kShelfParts> correct_parts(const ShelfPose& gt, const ShelfPose& pred, double alpha, PartTest test) {
  const auto scores = score_parts(gt, pred, alpha, test);
  std::array<bool, kShelfParts> ok{};
  for (int k = 0; k < kShelfParts; ++k) ok[k] = scores[k].error_m <= scores[k].limit_m;  // NaN: false
  return ok;
}

ShelfPcpResult evaluate_shelf_pcp(const std::vector<PcpFrame>& frames, const ShelfPcpOptions& options) {
  std::map<int, ActorPcp> actors;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const PcpFrame& fr = frames[f];
    for (const ShelfPose& gt : fr.gt) {
      ActorPcp& a = actors[gt.id];
      a.id = gt.id;
      ++a.frames;
      const int m = nearest_prediction(gt, fr.pred);
      if (m < 0) {  // nothing to match: 10 wrong parts
        for (int k = 0; k < kShelfParts; ++k) a.lost.push_back({static_cast<int>(f), k});
        continue;
      }
      ++a.matched;
      const ShelfPose& p = fr.pred[m];
      for (PartScore s : score_parts(gt, p, options.alpha, options.test)) {
        const bool ok = s.error_m <= s.limit_m;
        a.part_correct[s.part] += ok;
        s.frame = static_cast<int>(f);
        if (!ok) a.lost.push_back(s);
      }
      if (shelf_mean_distance(gt, p) <= options.mpjpe_max_error_m)
        for (int j = 0; j < kShelfJoints; ++j)
          if (gt.valid[j] && p.valid[j]) {
            a.mpjpe_sum_m += (gt.joints.col(j) - p.joints.col(j)).norm();
            ++a.mpjpe_joints;
          }
    }
  }
  ShelfPcpResult r;
  for (auto& [id, a] : actors) r.actors.push_back(a);
  double sum = 0;
  int n = 0;
  for (int id : options.average_actors)
    if (const ActorPcp* a = r.find(id); a && a->frames > 0) {
      sum += a->pcp();
      ++n;
    }
  if (n) r.average = sum / n;
  return r;
}

}  // namespace edgescene::eval
