// decode(): FlatBuffers bytes → core types. The verifier guards offsets and sizes; everything after it
// checks what the verifier cannot: ids (length, UTF-8, control characters), finiteness of every decoded
// number, and the core types' invariants. Vectors of 8-byte scalars or structs are copied out with
// memcpy: the verifier only checks their 4-byte length prefix, so their elements may be misaligned.
#include <cfloat>
#include <cmath>
#include <cstring>
#include <memory>

#include "messages_generated.h"
#include "net/codec.hpp"
#include "net/quantised_joints.hpp"
#include "net/wire_id.hpp"

namespace edgescene::net {

namespace {

namespace fb = edgescene::net::fb;
using R = DecodeReason;

struct Invalid {
  DecodeReason reason;
  std::string why;
};

bool finite(float v) { return std::isfinite(v); }
template <class... T>
bool all_finite(T... v) {
  return (finite(v) && ...);
}

std::string checked_id(const flatbuffers::String* s, const char* message, const CodecOptions& o) {
  std::string id = s ? s->str() : std::string();
  if (const auto bad = check_wire_id(id, o.max_id_bytes)) {
    const char* what = *bad == R::kIdTooLong       ? ": id longer than the limit"
                       : *bad == R::kIdInvalidUtf8 ? ": id is not valid UTF-8"
                                                   : ": id holds a control character";
    throw Invalid{*bad, std::string(message) + what};
  }
  return id;
}

Eigen::Vector4d box4(const fb::Box4* b, const char* message) {
  if (!b) return Eigen::Vector4d::Zero();
  if (!all_finite(b->x0(), b->y0(), b->x1(), b->y1()))
    throw Invalid{R::kNonFinite, std::string(message) + ": non-finite box"};
  return Eigen::Vector4d(b->x0(), b->y0(), b->x1(), b->y1());
}

float checked_score(float s, const char* message) {
  if (!finite(s)) throw Invalid{R::kNonFinite, std::string(message) + ": non-finite score"};
  return s;
}

Eigen::Matrix2d cov2(float xx, float xy, float yy) {
  Eigen::Matrix2d c;
  c << xx, xy, xy, yy;
  return c;
}

// The checks both quantised joint records share: only the occluded flag bit is known, and the
// float16 covariance must be finite. Returns the covariance.
template <class Record>
Eigen::Matrix2d checked_half_cov(const Record& k, const char* message, const char* joint) {
  if (k.flags() & ~1u) throw Invalid{R::kInconsistent, std::string(message) + ": unknown " + joint + " flag bits"};
  const float xx = from_half(k.cxx()), xy = from_half(k.cxy()), yy = from_half(k.cyy());
  if (!all_finite(xx, xy, yy)) throw Invalid{R::kNonFinite, std::string(message) + ": non-finite " + joint};
  return cov2(xx, xy, yy);
}

template <class Vec>
void check_joint_count(const Vec* v, const char* message) {
  if (v && v->size() > kNumJoints)
    throw Invalid{R::kInconsistent, std::string(message) + ": more joints than joint slots"};
}

void get_keypoints(const fb::Person25D& p, Person2D& q) {
  if (p.keypoints() && p.keypoints_q())
    throw Invalid{R::kInconsistent, "Pose25DList: a person with both keypoint records"};
  check_joint_count(p.keypoints(), "Pose25DList");
  check_joint_count(p.keypoints_q(), "Pose25DList");
  if (p.keypoints())
    for (flatbuffers::uoffset_t j = 0; j < p.keypoints()->size(); ++j) {
      const fb::Keypoint25D* k = p.keypoints()->Get(j);
      if (!all_finite(k->x(), k->y(), k->conf(), k->cxx(), k->cxy(), k->cyy(), k->depth(), k->depth_sigma()))
        throw Invalid{R::kNonFinite, "Pose25DList: non-finite keypoint"};
      Keypoint2D& o = q.keypoints[j];
      o.px = {k->x(), k->y()};
      o.conf = k->conf();
      o.cov = cov2(k->cxx(), k->cxy(), k->cyy());
      o.depth = k->depth();
      o.depth_sigma = k->depth_sigma();
      o.occluded = k->occluded();
    }
  if (p.keypoints_q())
    for (flatbuffers::uoffset_t j = 0; j < p.keypoints_q()->size(); ++j) {
      const fb::Keypoint25DQ* k = p.keypoints_q()->Get(j);
      Keypoint2D& o = q.keypoints[j];
      o.px = Eigen::Vector2d(k->x(), k->y()) * kPixelStep;
      o.conf = k->conf() / 255.0;
      o.cov = checked_half_cov(*k, "Pose25DList", "keypoint");
      o.depth = k->depth_mm() * kMmStep;
      o.depth_sigma = k->depth_sigma_mm() * kMmStep;
      o.occluded = k->flags() & 1u;
    }
}

PoseView get(const fb::Pose25DList& m, const CodecOptions& o) {
  PoseView v;
  v.camera_id = checked_id(m.camera_id(), "Pose25DList", o);
  v.stamp = m.stamp();
  if (!finite(m.feedback_delay())) throw Invalid{R::kNonFinite, "Pose25DList: non-finite feedback_delay"};
  v.feedback_delay = m.feedback_delay();
  if (m.persons())
    for (const auto* p : *m.persons()) {
      Person2D q;
      q.box = box4(p->box(), "Pose25DList");
      q.score = checked_score(p->score(), "Pose25DList");
      q.track_id = p->track_id();
      get_keypoints(*p, q);
      v.persons.push_back(q);
    }
  return v;
}

void get_probs(const fb::SemanticCloud& m, int k, SemanticCloud& c) {
  const int C = c.num_classes;
  const bool all = k == C;
  const std::size_t n = c.points.size();
  const std::size_t np = m.probs() ? m.probs()->size() : 0;
  const std::size_t nc = m.classes() ? m.classes()->size() : 0;
  if (np != n * static_cast<std::size_t>(k))
    throw Invalid{R::kInconsistent, "SemanticCloud: probs size != points × top_k"};
  if (!all && nc != np) throw Invalid{R::kInconsistent, "SemanticCloud: classes size != probs size"};
  constexpr float kFloor = 0.5f / 255.f;
  c.probs.assign(n * C, 0.f);
  const std::uint8_t* q = np ? m.probs()->data() : nullptr;
  const std::uint8_t* cls = nc ? m.classes()->data() : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    float* row = c.probs.data() + i * C;
    if (all) {
      for (int j = 0; j < C; ++j) row[j] = std::max(kFloor, q[i * k + j] / 255.f);
      continue;
    }
    float sum = 0;
    for (int j = 0; j < k; ++j) {
      const int cj = cls[i * k + j];
      if (cj >= C) throw Invalid{R::kInconsistent, "SemanticCloud: class index out of range"};
      if (row[cj] > 0) throw Invalid{R::kInconsistent, "SemanticCloud: class sent twice for one point"};
      row[cj] = std::max(kFloor, q[i * k + j] / 255.f);
      sum += q[i * k + j] / 255.f;
    }
    const float rest = std::max(kFloor, (1.f - sum) / static_cast<float>(C - k));
    for (int j = 0; j < C; ++j)
      if (row[j] == 0) row[j] = rest;
  }
}

SemanticCloud get(const fb::SemanticCloud& m, const CodecOptions& o) {
  SemanticCloud c;
  c.sensor_id = checked_id(m.sensor_id(), "SemanticCloud", o);
  c.stamp = m.stamp();
  c.num_classes = m.num_classes();
  const int C = c.num_classes;
  if (C <= 0 || C > o.max_classes) throw Invalid{R::kInconsistent, "SemanticCloud: bad num_classes"};
  if (!finite(m.scale())) throw Invalid{R::kNonFinite, "SemanticCloud: non-finite scale"};
  if (!(m.scale() > 0)) throw Invalid{R::kInconsistent, "SemanticCloud: bad scale"};
  // |int16| ≤ 32768: a scale this large makes some point ±inf (the finite scale alone does not bound it).
  if (!(m.scale() <= FLT_MAX / 32768.f)) throw Invalid{R::kNonFinite, "SemanticCloud: scale × int16 overflows"};
  const int k = m.top_k();
  if (k <= 0 || k > C) throw Invalid{R::kInconsistent, "SemanticCloud: bad top_k"};
  const std::size_t n = m.points() ? m.points()->size() : 0;
  c.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const fb::Point16* p = m.points()->Get(static_cast<flatbuffers::uoffset_t>(i));
    c.points[i] = Eigen::Vector3f(p->x(), p->y(), p->z()) * m.scale();
    if (!c.points[i].allFinite()) throw Invalid{R::kNonFinite, "SemanticCloud: non-finite point"};
  }
  get_probs(m, k, c);
  return c;
}

void get_joints(const fb::FeedbackPerson& p, FeedbackPerson& q) {
  if (p.joints() && p.joints_q()) throw Invalid{R::kInconsistent, "Feedback: a person with both joint records"};
  check_joint_count(p.joints(), "Feedback");
  check_joint_count(p.joints_q(), "Feedback");
  if (p.joints())
    for (flatbuffers::uoffset_t j = 0; j < p.joints()->size(); ++j) {
      const fb::FeedbackJoint25D* k = p.joints()->Get(j);
      if (!all_finite(k->x(), k->y(), k->cxx(), k->cxy(), k->cyy(), k->score()))
        throw Invalid{R::kNonFinite, "Feedback: non-finite joint"};
      q.joints[j].px = {k->x(), k->y()};
      q.joints[j].cov = cov2(k->cxx(), k->cxy(), k->cyy());
      q.joints[j].score = k->score();
      q.joints[j].occluded = k->occluded();
    }
  if (p.joints_q())
    for (flatbuffers::uoffset_t j = 0; j < p.joints_q()->size(); ++j) {
      const fb::FeedbackJoint25DQ* k = p.joints_q()->Get(j);
      q.joints[j].px = Eigen::Vector2d(k->x(), k->y()) * kPixelStep;
      q.joints[j].cov = checked_half_cov(*k, "Feedback", "joint");
      q.joints[j].score = k->score() / 255.0;
      q.joints[j].occluded = k->flags() & 1u;
    }
}

Feedback get(const fb::Feedback& m, const CodecOptions& o) {
  Feedback out;
  out.camera_id = checked_id(m.camera_id(), "Feedback", o);
  out.sensor_stamp = m.sensor_stamp();
  if (!finite(m.predicted_delay())) throw Invalid{R::kNonFinite, "Feedback: non-finite predicted_delay"};
  out.predicted_delay = m.predicted_delay();
  if (m.persons())
    for (const auto* p : *m.persons()) {
      FeedbackPerson q;
      q.track_id = p->track_id();
      q.box = box4(p->box(), "Feedback");
      get_joints(*p, q);
      out.persons.push_back(q);
    }
  return out;
}

Persons3D get(const fb::Persons3D& m, const CodecOptions&) {
  Persons3D out;
  out.stamp = m.stamp();
  if (m.persons())
    for (const auto* p : *m.persons()) {
      Person3D q;
      q.id = p->id();
      q.score = checked_score(p->score(), "Persons3D");
      q.views = p->views();
      check_joint_count(p->joints(), "Persons3D");
      if (p->joints())
        for (flatbuffers::uoffset_t j = 0; j < p->joints()->size(); ++j) {
          const fb::Joint3D* k = p->joints()->Get(j);
          if (!all_finite(k->x(), k->y(), k->z(), k->cxx(), k->cxy(), k->cxz(), k->cyy(), k->cyz(), k->czz(),
                          k->conf()))
            throw Invalid{R::kNonFinite, "Persons3D: non-finite joint"};
          Joint3D& o = q.joints[j];
          o.pos = {k->x(), k->y(), k->z()};
          o.cov << k->cxx(), k->cxy(), k->cxz(), k->cxy(), k->cyy(), k->cyz(), k->cxz(), k->cyz(), k->czz();
          o.conf = k->conf();
          o.carried = k->carried();
        }
      out.persons.push_back(q);
    }
  return out;
}

// Voxel holds a uint64: its vector's elements need not be 8-byte aligned (only the length prefix is
// checked), so each is copied into an aligned local before any member is read.
std::vector<map::OutputVoxel> voxels(const flatbuffers::Vector<const fb::Voxel*>* vs) {
  std::vector<map::OutputVoxel> out;
  if (!vs) return out;
  out.reserve(vs->size());
  const auto* raw = reinterpret_cast<const std::uint8_t*>(vs->Data());
  for (flatbuffers::uoffset_t i = 0; i < vs->size(); ++i) {
    fb::Voxel v;
    std::memcpy(&v, raw + i * sizeof(fb::Voxel), sizeof(fb::Voxel));
    if (!all_finite(v.x(), v.y(), v.z(), v.prob())) throw Invalid{R::kNonFinite, "MapUpdate: non-finite voxel"};
    out.push_back({v.key(), {v.x(), v.y(), v.z()}, v.cls(), v.prob(), v.prior()});
  }
  return out;
}

map::MapUpdate get(const fb::MapUpdate& m, const CodecOptions&) {
  map::MapUpdate out;
  out.stamp = m.stamp();
  out.voxels = voxels(m.voxels());
  out.changed = voxels(m.changed());
  if (const auto* r = m.removed()) {  // [ulong]: same alignment caveat as the voxels
    out.removed.resize(r->size());
    for (flatbuffers::uoffset_t i = 0; i < r->size(); ++i) {
      std::uint64_t key;
      std::memcpy(&key, r->Data() + i * sizeof key, sizeof key);
      out.removed[i] = flatbuffers::EndianScalar(key);
    }
  }
  return out;
}

std::optional<Message> decode_aligned(std::span<const std::uint8_t> bytes, DecodeError& error, const CodecOptions& o) {
  auto fail = [&](DecodeReason reason, std::string detail) -> std::optional<Message> {
    error = {reason, std::move(detail)};
    return std::nullopt;
  };
  if (bytes.size() < 8) return fail(R::kTooShort, "shorter than a FlatBuffer header");
  if (!fb::EnvelopeBufferHasIdentifier(bytes.data()))
    return fail(R::kNotEdgescene, "wrong file identifier (not an edgescene message)");
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!fb::VerifyEnvelopeBuffer(verifier)) return fail(R::kMalformed, "FlatBuffers verifier rejected the buffer");
  const fb::Envelope* e = fb::GetEnvelope(bytes.data());
  if (!e->body()) return fail(R::kNoBody, "message without a body");
  Message m;
  m.header = {e->seq(), e->sent()};
  try {
    switch (e->body_type()) {
      case fb::Body_Pose25DList:
        m.body = get(*e->body_as_Pose25DList(), o);
        break;
      case fb::Body_SemanticCloud:
        m.body = get(*e->body_as_SemanticCloud(), o);
        break;
      case fb::Body_Feedback:
        m.body = get(*e->body_as_Feedback(), o);
        break;
      case fb::Body_Persons3D:
        m.body = get(*e->body_as_Persons3D(), o);
        break;
      case fb::Body_MapUpdate:
        m.body = get(*e->body_as_MapUpdate(), o);
        break;
      default:
        return fail(R::kNoBody, "unknown or empty message body");
    }
  } catch (const Invalid& x) {
    return fail(x.reason, x.why);
  }
  return m;
}

}  // namespace

std::optional<Message> decode(std::span<const std::uint8_t> bytes, DecodeError& error, const CodecOptions& options) {
  // The verifier checks alignment relative to the buffer's start: that holds in memory only when the
  // start itself is aligned (8 = the schema's widest scalar). A misaligned buffer is copied first.
  if (reinterpret_cast<std::uintptr_t>(bytes.data()) % 8 == 0) return decode_aligned(bytes, error, options);
  const std::unique_ptr<std::uint64_t[]> copy(new std::uint64_t[(bytes.size() + 7) / 8]);
  std::memcpy(copy.get(), bytes.data(), bytes.size());
  return decode_aligned({reinterpret_cast<const std::uint8_t*>(copy.get()), bytes.size()}, error, options);
}

std::optional<Message> decode(std::span<const std::uint8_t> bytes, std::string* why, const CodecOptions& options) {
  DecodeError error;
  std::optional<Message> m = decode(bytes, error, options);
  if (!m && why) *why = std::move(error.detail);
  return m;
}

}  // namespace edgescene::net
