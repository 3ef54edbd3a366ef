#include "eval/datasets/paf_grouping.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "core/skeleton.hpp"

namespace edgescene::eval {

namespace {

// OpenPose's BODY_25 connection order (root outward). The last limb of each tree branch is visited
// after its parent, so a normal person is built by extension only.
constexpr std::array<std::pair<int, int>, kBody25Pafs> kConnectOrder = {{
    {1, 8},   {1, 2},  {1, 5},   {2, 3},   {3, 4},   {5, 6},   {6, 7},   {8, 9},   {9, 10},
    {10, 11}, {8, 12}, {12, 13}, {13, 14}, {1, 0},   {0, 15},  {15, 17}, {0, 16},  {16, 18},
    {2, 17},  {5, 18}, {14, 19}, {19, 20}, {14, 21}, {11, 22}, {22, 23}, {11, 24},
}};

bool redundant(std::pair<int, int> limb) { return limb == std::pair{2, 17} || limb == std::pair{5, 18}; }

int paf_index(std::pair<int, int> limb) {
  const auto& pairs = body25_paf_pairs();
  for (int p = 0; p < kBody25Pafs; ++p)
    if (pairs[p] == limb) return p;
  throw std::logic_error("BODY_25 limb missing from the PAF pair list");
}

int kept_joints(const Body25Person& p) {
  int n = 0;
  for (int j = 0; j < kBody25Joints; ++j)
    if (p.candidate[j] >= 0 && body25_to_joint()[j] >= 0) ++n;
  return n;
}

}  // namespace

int Body25Person::count() const {
  return static_cast<int>(std::count_if(candidate.begin(), candidate.end(), [](int c) { return c >= 0; }));
}

std::vector<Body25Person> group_body25(const Body25Candidates& view, const PafGroupingOptions& options) {
  std::vector<Body25Person> persons;
  // owner[j][c]: person index owning candidate c of joint j, or -1.
  std::array<std::vector<int>, kBody25Joints> owner;
  for (int j = 0; j < kBody25Joints; ++j) owner[j].assign(view.joints[j].size(), -1);
  auto cand_score = [&](int j, int c) { return view.joints[j][c].score; };
  auto set = [&](int person, int j, int c) {
    persons[person].candidate[j] = c;
    owner[j][c] = person;
  };

  for (const auto& limb : kConnectOrder) {
    const auto [ja, jb] = limb;
    const Eigen::MatrixXd& paf = view.paf[paf_index(limb)];
    if (paf.size() == 0) continue;

    // Candidate pairs above threshold, best first; ties broken by index for determinism.
    std::vector<std::tuple<double, int, int>> pairs;
    for (int a = 0; a < paf.rows(); ++a)
      for (int b = 0; b < paf.cols(); ++b) {
        const double raw = paf(a, b);
        const double s = options.paf_power == 1.0 ? raw : std::pow(std::max(raw, 0.0), options.paf_power);
        if (s > options.paf_threshold) pairs.emplace_back(s, a, b);
      }
    std::stable_sort(pairs.begin(), pairs.end(),
                     [](const auto& x, const auto& y) { return std::get<0>(x) > std::get<0>(y); });

    std::vector<bool> used_a(paf.rows(), false), used_b(paf.cols(), false);
    for (const auto& [s, a, b] : pairs) {
      if (used_a[a] || used_b[b]) continue;
      used_a[a] = used_b[b] = true;

      const int pa = owner[ja][a];
      const int pb = owner[jb][b];
      if (pa < 0 && pb < 0) {
        if (redundant(limb)) continue;
        persons.emplace_back();
        const int p = static_cast<int>(persons.size()) - 1;
        set(p, ja, a);
        set(p, jb, b);
        persons.back().score = cand_score(ja, a) + cand_score(jb, b) + s;
      } else if (pa >= 0 && pb < 0) {
        Body25Person& P = persons[pa];
        if (P.candidate[jb] >= 0) continue;  // already has another B
        set(pa, jb, b);
        P.score += cand_score(jb, b) + s;
      } else if (pb >= 0 && pa < 0) {
        Body25Person& P = persons[pb];
        if (P.candidate[ja] >= 0) continue;
        set(pb, ja, a);
        P.score += cand_score(ja, a) + s;
      } else if (pa != pb) {
        Body25Person& A = persons[pa];
        Body25Person& B = persons[pb];
        bool disjoint = true;
        for (int j = 0; j < kBody25Joints; ++j)
          if (A.candidate[j] >= 0 && B.candidate[j] >= 0) disjoint = false;
        if (!disjoint) continue;
        for (int j = 0; j < kBody25Joints; ++j)
          if (B.candidate[j] >= 0) set(pa, j, B.candidate[j]);
        A.score += B.score + s;
        B = Body25Person{};  // emptied; removed below
      }
    }
  }

  std::vector<Body25Person> out;
  for (auto& p : persons) {
    const int n = p.count();
    if (n == 0 || kept_joints(p) < options.min_joints || p.score / n < options.min_mean_score) continue;
    out.push_back(p);
  }
  return out;
}

std::vector<Person2D> to_persons(const Body25Candidates& view, const std::vector<Body25Person>& grouped,
                                 const PafGroupingOptions& options) {
  std::vector<Person2D> out;
  out.reserve(grouped.size());
  const auto& map = body25_to_joint();
  for (const auto& g : grouped) {
    Person2D p;
    for (int j = 0; j < kBody25Joints; ++j) {
      const int c = g.candidate[j];
      const int joint = map[j];
      if (c < 0 || joint < 0) continue;
      const JointCandidate& k = view.joints[j][c];
      p.keypoints[joint] = make_keypoint(k.px, k.score, options.keypoints);
    }
    p.update_score_and_box();
    out.push_back(p);
  }
  return out;
}

std::vector<Person2D> group_persons(const Body25Candidates& view, const PafGroupingOptions& options) {
  std::vector<Person2D> persons = to_persons(view, group_body25(view, options), options);
  std::erase_if(persons, [&](const Person2D& p) { return p.num_valid() < options.min_joints; });
  return persons;
}

std::vector<std::vector<PoseView>> read_fourda_shelf(const std::filesystem::path& dir, const Rig& rig,
                                                     const PafGroupingOptions& options) {
  if (rig.size() == 0) throw std::runtime_error("read_fourda_shelf: the rig has no cameras");
  std::vector<FourDADetections> det;
  det.reserve(rig.size());
  for (const Camera& cam : rig.cameras) {
    const std::filesystem::path file = dir / "detection" / (cam.id + ".txt");
    if (!std::filesystem::exists(file))
      throw std::runtime_error("read_fourda_shelf: no detection file " + file.string() + " for camera '" + cam.id +
                               "'");
    det.push_back(read_fourda_detections(file, cam.image_size));
    if (det.back().frames.size() != det.front().frames.size())
      throw std::runtime_error("read_fourda_shelf: " + file.string() + " has " +
                               std::to_string(det.back().frames.size()) + " frames, camera '" + rig.cameras.front().id +
                               "' has " + std::to_string(det.front().frames.size()));
  }
  const std::size_t frames = det.front().frames.size();
  std::vector<std::vector<PoseView>> out(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    out[f].resize(rig.size());
    for (std::size_t c = 0; c < rig.size(); ++c) {
      PoseView& v = out[f][c];
      v.camera_id = rig.cameras[c].id;
      v.stamp = from_seconds(static_cast<double>(f) / kShelfFps);
      v.persons = group_persons(det[c].frames[f], options);
    }
  }
  return out;
}

}  // namespace edgescene::eval
