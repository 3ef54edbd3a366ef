#include "eval/metrics/shelf_joints.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <stdexcept>

#include "core/skeleton.hpp"

namespace edgescene::eval {

namespace {

using OptVec = std::optional<Eigen::Vector3d>;

OptVec mean_of(const OptVec& a, const OptVec& b) {
  if (a && b) return Eigen::Vector3d((*a + *b) / 2);
  return a ? a : b;
}

// What the head rules need, each optional; the fallbacks of the header are applied here.
struct HeadSources {
  OptVec r_shoulder, l_shoulder, neck, r_hip, l_hip, pelvis, nose, r_ear, l_ear, r_eye, l_eye;
};

void apply_head(const HeadSources& s, HeadRule rule, ShelfPose& out) {
  if (!s.r_shoulder || !s.l_shoulder) return;
  const Eigen::Vector3d shoulder_centre = (*s.r_shoulder + *s.l_shoulder) / 2;
  OptVec ears = mean_of(s.r_ear, s.l_ear);
  if (!ears) ears = mean_of(s.r_eye, s.l_eye);
  if (rule == HeadRule::kFourDA) {
    if (!ears) ears = s.nose;
    if (!ears) return;
    const Eigen::Vector3d neck = s.neck ? *s.neck : shoulder_centre;
    OptVec pelvis = s.pelvis;
    if (!pelvis && s.r_hip && s.l_hip) pelvis = Eigen::Vector3d((*s.r_hip + *s.l_hip) / 2);
    if (pelvis) {
      const HeadJoints h = fourda_head(*s.r_shoulder, *s.l_shoulder, *ears, neck, *pelvis);
      out.joints.col(kShelfBottomHead) = h.bottom;
      out.joints.col(kShelfTopHead) = h.top;
      out.valid[kShelfTopHead] = true;
    } else {
      out.joints.col(kShelfBottomHead) = (shoulder_centre + *ears) / 2;
    }
    out.valid[kShelfBottomHead] = true;
  } else {
    if (!s.nose) return;
    if (!ears) ears = s.nose;
    const HeadJoints h = voxelpose_head(shoulder_centre, *s.nose, *ears);
    out.joints.col(kShelfBottomHead) = h.bottom;
    out.joints.col(kShelfTopHead) = h.top;
    out.valid[kShelfBottomHead] = out.valid[kShelfTopHead] = true;
  }
}

// Shelf 0..11 ← SKEL19, then (12, 13) = (neck, nose) as raw inputs to the head rule, 14 = pelvis.
constexpr std::array<int, 15> kSkel19ForShelf15 = {13, 7, 2, 3, 8, 14, 15, 11, 5, 6, 12, 16, 1, 4, 0};

}  // namespace

int ShelfPose::num_valid() const {
  int n = 0;
  for (bool v : valid) n += v;
  return n;
}

ShelfPose ShelfPose::complete(const Shelf14& joints, int id) {
  ShelfPose p;
  p.id = id;
  p.joints = joints;
  p.valid.fill(true);
  return p;
}

const char* head_rule_name(HeadRule rule) { return rule == HeadRule::kFourDA ? "4da" : "voxelpose"; }

HeadJoints fourda_head(const Eigen::Vector3d& r_shoulder, const Eigen::Vector3d& l_shoulder,
                       const Eigen::Vector3d& ear_centre, const Eigen::Vector3d& neck, const Eigen::Vector3d& pelvis) {
  const Eigen::Vector3d shoulder_centre = (r_shoulder + l_shoulder) / 2;
  const Eigen::Vector3d face = (neck - pelvis).cross(r_shoulder - l_shoulder).normalized();
  HeadJoints h;
  h.bottom = (shoulder_centre + ear_centre) / 2;
  h.top = h.bottom + kFourDAFaceOffset * face + kFourDAUpOffset * Eigen::Vector3d::UnitZ();
  return h;
}

HeadJoints voxelpose_head(const Eigen::Vector3d& S, const Eigen::Vector3d& N, const Eigen::Vector3d& E) {
  HeadJoints h;
  h.bottom = 0.75 * (S + 0.5 * (N - S)) + 0.25 * (S + E) / 2;
  h.top = 0.75 * (S + (N - S).cwiseProduct(Eigen::Vector3d(0.75, 0.75, 1.5))) + 0.25 * (1.5 * E - 0.5 * S);
  return h;
}

ShelfPose to_shelf14(const Person3D& person, HeadRule rule) {
  ShelfPose out;
  out.id = person.id;
  const auto& body = shelf14_body_from_joint();
  for (int i = 0; i < 12; ++i) {
    const Joint3D& j = person.joints[body[i]];
    if (!j.valid()) continue;
    out.joints.col(i) = j.pos;
    out.valid[i] = true;
  }
  auto get = [&](int joint) -> OptVec {
    const Joint3D& j = person.joints[joint];
    return j.valid() ? OptVec(j.pos) : std::nullopt;
  };
  HeadSources s{get(kRShoulder), get(kLShoulder), get(kNeck), get(kRHip), get(kLHip), get(kMidHip),
                get(kNose),      get(kREar),      get(kLEar), get(kREye), get(kLEye)};
  apply_head(s, rule, out);
  return out;
}

const std::array<int, 15>& skel19_for_shelf15() { return kSkel19ForShelf15; }

ShelfPose skel19_to_shelf14(const Eigen::Matrix3Xd& skel19, const std::vector<bool>& active, HeadRule rule) {
  if (skel19.cols() != kSkel19Joints || (!active.empty() && active.size() != kSkel19Joints))
    throw std::invalid_argument("skel19_to_shelf14: expected 19 joints");
  auto get = [&](int j) -> OptVec {
    if (!active.empty() && !active[j]) return std::nullopt;
    return Eigen::Vector3d(skel19.col(j));
  };
  ShelfPose out;
  for (int i = 0; i < 12; ++i) {
    const OptVec p = get(kSkel19ForShelf15[i]);
    if (!p) continue;
    out.joints.col(i) = *p;
    out.valid[i] = true;
  }
  HeadSources s{get(5), get(6), get(1), get(2), get(3), get(0), get(4), get(9), get(10), {}, {}};
  apply_head(s, rule, out);
  return out;
}

}  // namespace edgescene::eval
