#pragma once
// What the codec fuzz target asserts about a decoded message: every number finite, every id valid
// (check_wire_id), and a decode → encode → decode round trip that keeps the message within the wire's
// quantisation steps. Header-only: used by the fuzz target alone.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "net/codec.hpp"
#include "net/wire_id.hpp"

namespace edgescene::net::fuzz {

[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "codec_fuzz: %s\n", what);
  std::abort();  // libFuzzer reports it as a crash and writes the input
}
inline void require(bool ok, const char* what) {
  if (!ok) fail(what);
}

// |a − b| within tol + 1e-6 relative (floats through doubles and back).
inline bool near(double a, double b, double tol = 0) { return std::abs(a - b) <= tol + 1e-6 * std::max(1.0, std::abs(a)); }
template <class M>
bool near_m(const M& a, const M& b, double tol = 0) {
  for (int i = 0; i < a.size(); ++i)
    if (!near(a.data()[i], b.data()[i], tol)) return false;
  return true;
}

inline void check_id(const std::string& id, const CodecOptions& o) { require(!check_wire_id(id, o.max_id_bytes), "accepted a bad id"); }

inline void check_finite(const Message& m, const CodecOptions& o) {
  const char* kMsg = "accepted a non-finite value";
  if (const auto* v = std::get_if<PoseView>(&m.body)) {
    check_id(v->camera_id, o);
    require(std::isfinite(v->feedback_delay), kMsg);
    for (const auto& p : v->persons) {
      require(p.box.allFinite() && std::isfinite(p.score), kMsg);
      for (const auto& k : p.keypoints)
        require(k.px.allFinite() && k.cov.allFinite() && std::isfinite(k.conf) && std::isfinite(k.depth) &&
                    std::isfinite(k.depth_sigma), kMsg);
    }
  } else if (const auto* c = std::get_if<SemanticCloud>(&m.body)) {
    check_id(c->sensor_id, o);
    require(c->consistent(), "accepted an inconsistent cloud");
    for (const auto& p : c->points) require(p.allFinite(), kMsg);
    for (float p : c->probs) require(std::isfinite(p) && p > 0 && p <= 1, "accepted a probability outside (0, 1]");
  } else if (const auto* f = std::get_if<Feedback>(&m.body)) {
    check_id(f->camera_id, o);
    require(std::isfinite(f->predicted_delay), kMsg);
    for (const auto& p : f->persons) {
      require(p.box.allFinite(), kMsg);
      for (const auto& j : p.joints) require(j.px.allFinite() && j.cov.allFinite() && std::isfinite(j.score), kMsg);
    }
  } else if (const auto* ps = std::get_if<Persons3D>(&m.body)) {
    for (const auto& p : ps->persons) {
      require(std::isfinite(p.score), kMsg);
      for (const auto& j : p.joints) require(j.pos.allFinite() && j.cov.allFinite() && std::isfinite(j.conf), kMsg);
    }
  } else {
    for (const auto* vs : {&std::get<map::MapUpdate>(m.body).voxels, &std::get<map::MapUpdate>(m.body).changed})
      for (const auto& v : *vs) require(v.position.allFinite() && std::isfinite(v.prob), kMsg);
  }
}

inline void same_poses(const PoseView& a, const PoseView& b) {
  require(a.camera_id == b.camera_id && a.stamp == b.stamp && near(a.feedback_delay, b.feedback_delay), "poses: header fields");
  require(a.persons.size() == b.persons.size(), "poses: person count");
  for (std::size_t i = 0; i < a.persons.size(); ++i) {
    const Person2D &p = a.persons[i], &q = b.persons[i];
    require(p.track_id == q.track_id && near(p.score, q.score) && near_m(p.box, q.box), "poses: person fields");
    for (int j = 0; j < kNumJoints; ++j) {
      const Keypoint2D &x = p.keypoints[j], &y = q.keypoints[j];
      require(near_m(x.px, y.px) && near_m(x.cov, y.cov) && near(x.conf, y.conf) && near(x.depth, y.depth) &&
                  near(x.depth_sigma, y.depth_sigma) && x.occluded == y.occluded, "poses: keypoint changed");
    }
  }
}

// Re-encoded with every class: probabilities move by at most half a 1/255 step, points by half the
// re-encoding's step (the encoder picks its own scale).
inline void same_cloud(const SemanticCloud& a, const SemanticCloud& b) {
  require(a.sensor_id == b.sensor_id && a.stamp == b.stamp && a.num_classes == b.num_classes, "cloud: header fields");
  require(a.size() == b.size() && b.consistent(), "cloud: point count");
  float max_abs = 0;
  for (const auto& p : a.points) max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
  const double step = std::max(0.001, max_abs / 32767.0);
  for (std::size_t i = 0; i < a.size(); ++i) require(near_m(a.points[i], b.points[i], step / 2), "cloud: point moved");
  for (std::size_t i = 0; i < a.probs.size(); ++i) require(near(a.probs[i], b.probs[i], 0.5 / 255), "cloud: probability moved");
}

inline void same_feedback(const Feedback& a, const Feedback& b) {
  require(a.camera_id == b.camera_id && a.sensor_stamp == b.sensor_stamp && near(a.predicted_delay, b.predicted_delay),
          "feedback: header fields");
  require(a.persons.size() == b.persons.size(), "feedback: person count");
  for (std::size_t i = 0; i < a.persons.size(); ++i) {
    const FeedbackPerson &p = a.persons[i], &q = b.persons[i];
    require(p.track_id == q.track_id && near_m(p.box, q.box), "feedback: person fields");
    for (int j = 0; j < kNumJoints; ++j) {
      const FeedbackJoint &x = p.joints[j], &y = q.joints[j];
      require(near_m(x.px, y.px) && near_m(x.cov, y.cov) && near(x.score, y.score) && x.occluded == y.occluded,
              "feedback: joint changed");
    }
  }
}

// Persons3D and MapUpdate carry floats only: exact, but for a joint slot left out, whose default
// covariance (double 0.01) comes back as float.
inline void same_persons(const Persons3D& a, const Persons3D& b) {
  require(a.stamp == b.stamp && a.persons.size() == b.persons.size(), "persons: header fields");
  for (std::size_t i = 0; i < a.persons.size(); ++i) {
    const Person3D &p = a.persons[i], &q = b.persons[i];
    require(p.id == q.id && p.views == q.views && p.score == q.score, "persons: person fields");
    for (int j = 0; j < kNumJoints; ++j)
      require(p.joints[j].pos == q.joints[j].pos && near_m(p.joints[j].cov, q.joints[j].cov) &&
                  p.joints[j].conf == q.joints[j].conf && p.joints[j].carried == q.joints[j].carried, "persons: joint changed");
  }
}

inline void same_map(const map::MapUpdate& a, const map::MapUpdate& b) {
  require(a.stamp == b.stamp && a.removed == b.removed, "map: stamp or removed");
  for (auto [x, y] : {std::pair{&a.voxels, &b.voxels}, std::pair{&a.changed, &b.changed}}) {
    require(x->size() == y->size(), "map: voxel count");
    for (std::size_t i = 0; i < x->size(); ++i) {
      const map::OutputVoxel &u = (*x)[i], &v = (*y)[i];
      // cls travels as int16: the decoded value always fits.
      require(u.key == v.key && u.position == v.position && u.cls == v.cls && u.prob == v.prob && u.prior == v.prior,
              "map: voxel changed");
    }
  }
}

inline void same_message(const Message& a, const Message& b) {
  require(a.header.seq == b.header.seq && a.header.sent == b.header.sent && a.kind() == b.kind(), "header or kind");
  switch (a.kind()) {
    case MessageKind::kPoses: return same_poses(std::get<PoseView>(a.body), std::get<PoseView>(b.body));
    case MessageKind::kCloud: return same_cloud(std::get<SemanticCloud>(a.body), std::get<SemanticCloud>(b.body));
    case MessageKind::kFeedback: return same_feedback(std::get<Feedback>(a.body), std::get<Feedback>(b.body));
    case MessageKind::kPersons: return same_persons(std::get<Persons3D>(a.body), std::get<Persons3D>(b.body));
    case MessageKind::kMap: return same_map(std::get<map::MapUpdate>(a.body), std::get<map::MapUpdate>(b.body));
  }
}

}  // namespace edgescene::net::fuzz
