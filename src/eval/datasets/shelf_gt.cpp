#include "eval/datasets/shelf_gt.hpp"

#include <cmath>
#include <fstream>
#include <istream>
#include <stdexcept>

#include "eval/datasets/token_reader.hpp"

namespace edgescene::eval {

namespace {}  // namespace

std::vector<bool> SkeletonBody::active_flags() const {
  std::vector<bool> a(static_cast<std::size_t>(conf.size()));
  for (Eigen::Index j = 0; j < conf.size(); ++j) a[j] = conf[j] > 0;
  return a;
}

const SkeletonBody* SkeletonFrame::find(int id) const {
  for (const auto& b : bodies)
    if (b.id == id) return &b;
  return nullptr;
}

SkeletonSequence parse_skeleton_text(std::istream& in, const std::string& name) {
  TokenReader tok(in, "skeleton file", name);
  SkeletonSequence seq;
  seq.joint_count = tok.integer("joint count", 1, 1000);
  const int frames = tok.integer("frame count", 0, 10'000'000);
  const int J = seq.joint_count;
  for (int f = 0; f < frames; ++f) {  // frames added as they are read, not sized by the header's count
    tok.set_frame(f);
    const int n = tok.integer("person count", 0, 1000);
    auto& bodies = seq.frames.emplace_back().bodies;
    bodies.resize(n);
    for (auto& b : bodies) {
      b.id = tok.integer("person id", 0, 1'000'000);
      b.joints.resize(3, J);
      b.conf.resize(J);
      for (int r = 0; r < 3; ++r)
        for (int j = 0; j < J; ++j) b.joints(r, j) = tok.number("joint coordinate");
      for (int j = 0; j < J; ++j) b.conf[j] = tok.number("joint confidence");
    }
  }
  tok.set_frame(-1);
  if (!tok.at_end()) tok.fail("trailing tokens after " + std::to_string(frames) + " frames");
  return seq;
}

SkeletonSequence read_skeleton_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("skeleton file: cannot open " + file.string());
  return parse_skeleton_text(in, file.string());
}

Shelf15 skel19_to_shelf15(const SkeletonBody& body) {
  const ShelfPose p = skel19_to_shelf14(body.joints, body.active_flags());
  Shelf15 out;
  out.joints.leftCols<kShelfJoints>() = p.joints;
  std::copy(p.valid.begin(), p.valid.end(), out.valid.begin());
  const int pelvis = skel19_for_shelf15()[14];
  if (body.active(pelvis)) {
    out.joints.col(14) = body.joints.col(pelvis);
    out.valid[14] = true;
  }
  return out;
}

ShelfPose gt_to_shelf14(const SkeletonBody& body) {
  if (body.joints.cols() < kShelfJoints) throw std::invalid_argument("gt_to_shelf14: fewer than 14 joints");
  return ShelfPose::complete(body.joints.leftCols<kShelfJoints>(), body.id);
}

std::vector<std::vector<ShelfPose>> to_shelf14_frames(const SkeletonSequence& seq, HeadRule head_rule) {
  if (seq.joint_count != 14 && seq.joint_count != 15 && seq.joint_count != kSkel19Joints)
    throw std::runtime_error("to_shelf14_frames: unsupported joint count " + std::to_string(seq.joint_count) +
                             " (expected 14/15 = Shelf GT or 19 = SKEL19)");
  std::vector<std::vector<ShelfPose>> out(seq.frames.size());
  for (std::size_t f = 0; f < seq.frames.size(); ++f)
    for (const auto& b : seq.frames[f].bodies) {
      if (seq.joint_count == kSkel19Joints) {
        ShelfPose p = skel19_to_shelf14(b.joints, b.active_flags(), head_rule);
        p.id = b.id;
        out[f].push_back(p);
      } else {
        out[f].push_back(gt_to_shelf14(b));
      }
    }
  return out;
}

}  // namespace edgescene::eval
