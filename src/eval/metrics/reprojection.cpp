#include "eval/metrics/reprojection.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/hungarian.hpp"

namespace edgescene::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool usable(const Keypoint2D& k, const ReprojectionOptions& o) {
  return k.valid() && k.conf > o.min_conf && !(o.skip_occluded && k.occluded);
}

}  // namespace

void ReprojectionStats::add(const ReprojectionStats& o) {
  for (int c = 0; c < kNumJointClasses; ++c) {
    sum_px[c] += o.sum_px[c];
    count[c] += o.count[c];
  }
  persons_2d += o.persons_2d;
  associated += o.associated;
  samples_px.insert(samples_px.end(), o.samples_px.begin(), o.samples_px.end());
}

double ReprojectionStats::mean_px(JointClass c) const {
  const int i = static_cast<int>(c);
  return count[i] ? sum_px[i] / count[i] : kNaN;
}

double ReprojectionStats::avg_px() const {
  double s = 0;
  long n = 0;
  for (int c = 0; c < kNumJointClasses; ++c) {
    if (c == static_cast<int>(JointClass::kOther)) continue;
    s += sum_px[c];
    n += count[c];
  }
  return n ? s / n : kNaN;
}

ReprojectionStats reprojection_error(const Rig& rig, const std::vector<PoseView>& views,
                                     const std::vector<Person3D>& persons, const ReprojectionOptions& options) {
  ReprojectionStats stats;
  using Projected = std::array<std::optional<Eigen::Vector2d>, kNumJoints>;
  for (const PoseView& view : views) {
    const Camera* cam = rig.find(view.camera_id);
    if (!cam) throw std::invalid_argument("reprojection_error: camera '" + view.camera_id + "' is not in the rig");
    stats.persons_2d += static_cast<long>(view.persons.size());
    if (view.persons.empty() || persons.empty()) continue;

    std::vector<Projected> proj(persons.size());
    for (std::size_t p = 0; p < persons.size(); ++p)
      for (int j = 0; j < kNumJoints; ++j)
        if (persons[p].joints[j].valid()) proj[p][j] = cam->project(persons[p].joints[j].pos);

    // Cost = mean px distance over common joints; pairs with too few get a cost above the gate.
    const double blocked = 10 * options.gate_px + 1e6;
    Eigen::MatrixXd cost(view.persons.size(), persons.size());
    for (std::size_t d = 0; d < view.persons.size(); ++d)
      for (std::size_t p = 0; p < persons.size(); ++p) {
        double sum = 0;
        int n = 0;
        for (int j = 0; j < kNumJoints; ++j) {
          const Keypoint2D& k = view.persons[d].keypoints[j];
          if (!usable(k, options) || !proj[p][j]) continue;
          sum += (k.px - *proj[p][j]).norm();
          ++n;
        }
        cost(d, p) = n >= options.min_common_joints && n > 0 ? std::min(sum / n, blocked) : blocked;
      }
    const std::vector<int> match = solve_assignment(cost, options.gate_px);
    for (std::size_t d = 0; d < match.size(); ++d) {
      if (match[d] < 0) continue;
      ++stats.associated;
      for (int j = 0; j < kNumJoints; ++j) {
        const Keypoint2D& k = view.persons[d].keypoints[j];
        const auto& x = proj[match[d]][j];
        if (!usable(k, options) || !x) continue;
        const int c = static_cast<int>(joint_class(j));
        const double e = (k.px - *x).norm();
        stats.sum_px[c] += e;
        ++stats.count[c];
        if (options.keep_samples) stats.samples_px.push_back(e);
      }
    }
  }
  return stats;
}

}  // namespace edgescene::eval
