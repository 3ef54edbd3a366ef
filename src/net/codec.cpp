#include "net/codec.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>


#include "messages_generated.h"
#include "net/quantised_joints.hpp"

namespace edgescene::net {

namespace {

namespace fb = edgescene::net::fb;
using flatbuffers::FlatBufferBuilder;
using flatbuffers::Offset;

float f(double v) { return static_cast<float>(v); }

fb::Box4 box4(const Eigen::Vector4d& b) { return {f(b[0]), f(b[1]), f(b[2]), f(b[3])}; }
Eigen::Vector4d box4(const fb::Box4* b) {
  return b ? Eigen::Vector4d(b->x0(), b->y0(), b->x1(), b->y1()) : Eigen::Vector4d::Zero();
}

// ---- encode -------------------------------------------------------------------------------------

Offset<fb::Pose25DList> put(FlatBufferBuilder& b, const PoseView& v, const CodecOptions& o) {
  std::vector<Offset<fb::Person25D>> persons;
  persons.reserve(v.persons.size());
  std::vector<fb::Keypoint25D> kps;
  std::vector<fb::Keypoint25DQ> kqs;
  for (const auto& p : v.persons) {
    const fb::Box4 bx = box4(p.box);
    if (o.quantise_joints && quantise_all(p.keypoints, kqs)) {
      auto q = b.CreateVectorOfStructs(kqs);
      fb::Person25DBuilder pb(b);
      pb.add_box(&bx);
      pb.add_score(f(p.score));
      pb.add_track_id(p.track_id);
      pb.add_keypoints_q(q);
      persons.push_back(pb.Finish());
      continue;
    }
    kps.clear();
    for (const auto& k : p.keypoints)
      kps.emplace_back(f(k.px.x()), f(k.px.y()), f(k.conf), f(k.cov(0, 0)), f(k.cov(0, 1)), f(k.cov(1, 1)),
                       f(k.depth), f(k.depth_sigma), k.occluded);
    persons.push_back(fb::CreatePerson25D(b, &bx, f(p.score), p.track_id, b.CreateVectorOfStructs(kps)));
  }
  return fb::CreatePose25DList(b, b.CreateString(v.camera_id), v.stamp, f(v.feedback_delay), b.CreateVector(persons));
}

std::uint8_t q8(float p) { return static_cast<std::uint8_t>(std::lround(std::clamp(p, 0.f, 1.f) * 255.f)); }

Offset<fb::SemanticCloud> put(FlatBufferBuilder& b, const SemanticCloud& c, const CodecOptions& o) {
  float max_abs = 0;
  for (const auto& p : c.points) max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
  const float step = std::max(f(o.cloud_step), max_abs / 32767.f);
  const int C = c.num_classes;
  const int k = std::clamp(o.cloud_top_k, 1, std::max(1, C));
  const bool all = k >= C;
  if (!c.consistent()) throw std::invalid_argument("encode: SemanticCloud probs do not hold points × num_classes values");
  const std::size_t n = c.points.size();
  // Filled first, copied in after: a builder pointer from CreateUninitializedVector dies at the next Create.
  thread_local std::vector<std::uint8_t> pr, cl;
  pr.resize(n * k);
  cl.resize(all ? 0 : n * k);
  std::vector<int> order(static_cast<std::size_t>(std::max(C, 1)));
  for (std::size_t i = 0; i < n; ++i) {
    const std::span<const float> row = c.class_probs(i);
    if (all) {
      for (int j = 0; j < C; ++j) pr[i * k + j] = q8(row[j]);
      continue;
    }
    for (int j = 0; j < C; ++j) order[j] = j;
    std::partial_sort(order.begin(), order.begin() + k, order.begin() + C,
                      [&](int x, int y) { return row[x] > row[y] || (row[x] == row[y] && x < y); });
    for (int j = 0; j < k; ++j) {
      pr[i * k + j] = q8(row[order[j]]);
      cl[i * k + j] = static_cast<std::uint8_t>(order[j]);
    }
  }
  auto probs = b.CreateVector(pr);
  Offset<flatbuffers::Vector<std::uint8_t>> classes;
  if (!all) classes = b.CreateVector(cl);
  fb::Point16* pts = nullptr;
  auto points = b.CreateUninitializedVectorOfStructs(c.points.size(), &pts);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3f q = (c.points[i] / step).array().round().cwiseMax(-32767.f).cwiseMin(32767.f);
    pts[i] = fb::Point16(static_cast<int16_t>(q.x()), static_cast<int16_t>(q.y()), static_cast<int16_t>(q.z()));
  }
  auto id = b.CreateString(c.sensor_id);
  fb::SemanticCloudBuilder sb(b);
  sb.add_sensor_id(id);
  sb.add_stamp(c.stamp);
  sb.add_num_classes(C);
  sb.add_scale(step);
  sb.add_points(points);
  sb.add_probs(probs);
  sb.add_top_k(all ? C : k);
  if (!all) sb.add_classes(classes);
  return sb.Finish();
}

Offset<fb::Feedback> put(FlatBufferBuilder& b, const Feedback& fbk, const CodecOptions& o) {
  std::vector<Offset<fb::FeedbackPerson>> persons;
  std::vector<fb::FeedbackJoint25D> js;
  std::vector<fb::FeedbackJoint25DQ> qs;
  for (const auto& p : fbk.persons) {
    const fb::Box4 bx = box4(p.box);
    if (o.quantise_joints && quantise_all(p.joints, qs)) {
      auto q = b.CreateVectorOfStructs(qs);
      fb::FeedbackPersonBuilder pb(b);
      pb.add_track_id(p.track_id);
      pb.add_box(&bx);
      pb.add_joints_q(q);
      persons.push_back(pb.Finish());
      continue;
    }
    js.clear();
    for (const auto& j : p.joints)
      js.emplace_back(f(j.px.x()), f(j.px.y()), f(j.cov(0, 0)), f(j.cov(0, 1)), f(j.cov(1, 1)), f(j.score), j.occluded);
    persons.push_back(fb::CreateFeedbackPerson(b, p.track_id, &bx, b.CreateVectorOfStructs(js)));
  }
  return fb::CreateFeedback(b, b.CreateString(fbk.camera_id), fbk.sensor_stamp, f(fbk.predicted_delay),
                            b.CreateVector(persons));
}

Offset<fb::Persons3D> put(FlatBufferBuilder& b, const Persons3D& ps, const CodecOptions&) {
  std::vector<Offset<fb::Person3D>> persons;
  std::vector<fb::Joint3D> js;
  for (const auto& p : ps.persons) {
    js.clear();
    for (const auto& j : p.joints) {
      const auto& C = j.cov;
      js.emplace_back(f(j.pos.x()), f(j.pos.y()), f(j.pos.z()), f(C(0, 0)), f(C(0, 1)), f(C(0, 2)), f(C(1, 1)),
                      f(C(1, 2)), f(C(2, 2)), f(j.conf), j.carried);
    }
    persons.push_back(fb::CreatePerson3D(b, p.id, f(p.score), p.views, b.CreateVectorOfStructs(js)));
  }
  return fb::CreatePersons3D(b, ps.stamp, b.CreateVector(persons));
}

fb::Voxel voxel(const map::OutputVoxel& v) {
  return {v.key, v.position.x(), v.position.y(), v.position.z(), static_cast<int16_t>(v.cls), v.prior, v.prob};
}

Offset<fb::MapUpdate> put(FlatBufferBuilder& b, const map::MapUpdate& m, const CodecOptions&) {
  auto structs = [&](const std::vector<map::OutputVoxel>& vs) {
    std::vector<fb::Voxel> out;
    out.reserve(vs.size());
    for (const auto& v : vs) out.push_back(voxel(v));
    return b.CreateVectorOfStructs(out);
  };
  auto voxels = structs(m.voxels);
  auto changed = structs(m.changed);
  return fb::CreateMapUpdate(b, m.stamp, voxels, changed, b.CreateVector(m.removed));
}

// ---- decode -------------------------------------------------------------------------------------

struct Invalid {
  std::string why;
};

bool finite(float v) { return std::isfinite(v); }

Eigen::Matrix2d cov2(float xx, float xy, float yy) {
  Eigen::Matrix2d c;
  c << xx, xy, xy, yy;
  return c;
}

// The checks both quantised joint records share: only the occluded flag bit is known, and the
// float16 covariance must be finite. Returns the covariance.
template <class Record>
Eigen::Matrix2d checked_half_cov(const Record& k, const char* message, const char* joint) {
  if (k.flags() & ~1u) throw Invalid{std::string(message) + ": unknown " + joint + " flag bits"};
  const float xx = from_half(k.cxx()), xy = from_half(k.cxy()), yy = from_half(k.cyy());
  if (!finite(xx) || !finite(xy) || !finite(yy)) throw Invalid{std::string(message) + ": non-finite " + joint};
  return cov2(xx, xy, yy);
}

PoseView get(const fb::Pose25DList& m) {
  PoseView v;
  v.camera_id = m.camera_id() ? m.camera_id()->str() : "";
  v.stamp = m.stamp();
  v.feedback_delay = m.feedback_delay();
  if (!finite(m.feedback_delay())) throw Invalid{"Pose25DList: non-finite feedback_delay"};
  if (m.persons())
    for (const auto* p : *m.persons()) {
      Person2D q;
      q.box = box4(p->box());
      q.score = p->score();
      q.track_id = p->track_id();
      if (p->keypoints() && p->keypoints_q()) throw Invalid{"Pose25DList: a person with both keypoint records"};
      if (p->keypoints()) {
        if (p->keypoints()->size() > kNumJoints) throw Invalid{"Pose25DList: more keypoints than joint slots"};
        for (flatbuffers::uoffset_t j = 0; j < p->keypoints()->size(); ++j) {
          const fb::Keypoint25D* k = p->keypoints()->Get(j);
          for (float x : {k->x(), k->y(), k->conf(), k->cxx(), k->cxy(), k->cyy(), k->depth(), k->depth_sigma()})
            if (!finite(x)) throw Invalid{"Pose25DList: non-finite keypoint"};
          Keypoint2D& o = q.keypoints[j];
          o.px = {k->x(), k->y()};
          o.conf = k->conf();
          o.cov = cov2(k->cxx(), k->cxy(), k->cyy());
          o.depth = k->depth();
          o.depth_sigma = k->depth_sigma();
          o.occluded = k->occluded();
        }
      }
      if (p->keypoints_q()) {
        if (p->keypoints_q()->size() > kNumJoints) throw Invalid{"Pose25DList: more keypoints than joint slots"};
        for (flatbuffers::uoffset_t j = 0; j < p->keypoints_q()->size(); ++j) {
          const fb::Keypoint25DQ* k = p->keypoints_q()->Get(j);
          Keypoint2D& o = q.keypoints[j];
          o.px = Eigen::Vector2d(k->x(), k->y()) * kPixelStep;
          o.conf = k->conf() / 255.0;
          o.cov = checked_half_cov(*k, "Pose25DList", "keypoint");
          o.depth = k->depth_mm() * kMmStep;
          o.depth_sigma = k->depth_sigma_mm() * kMmStep;
          o.occluded = k->flags() & 1u;
        }
      }
      v.persons.push_back(q);
    }
  return v;
}

SemanticCloud get(const fb::SemanticCloud& m, const CodecOptions& o) {
  SemanticCloud c;
  c.sensor_id = m.sensor_id() ? m.sensor_id()->str() : "";
  c.stamp = m.stamp();
  c.num_classes = m.num_classes();
  const int C = c.num_classes;
  if (C <= 0 || C > o.max_classes) throw Invalid{"SemanticCloud: bad num_classes"};
  if (!(m.scale() > 0) || !finite(m.scale())) throw Invalid{"SemanticCloud: bad scale"};
  const int k = m.top_k();
  if (k <= 0 || k > C) throw Invalid{"SemanticCloud: bad top_k"};
  const bool all = k == C;
  const std::size_t n = m.points() ? m.points()->size() : 0;
  const std::size_t np = m.probs() ? m.probs()->size() : 0;
  if (np != n * static_cast<std::size_t>(k)) throw Invalid{"SemanticCloud: probs size != points × top_k"};
  const std::size_t nc = m.classes() ? m.classes()->size() : 0;
  if (!all && nc != np) throw Invalid{"SemanticCloud: classes size != probs size"};
  c.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const fb::Point16* p = m.points()->Get(static_cast<flatbuffers::uoffset_t>(i));
    c.points[i] = Eigen::Vector3f(p->x(), p->y(), p->z()) * m.scale();
  }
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
      if (cj >= C) throw Invalid{"SemanticCloud: class index out of range"};
      if (row[cj] > 0) throw Invalid{"SemanticCloud: class sent twice for one point"};
      row[cj] = std::max(kFloor, q[i * k + j] / 255.f);
      sum += q[i * k + j] / 255.f;
    }
    const float rest = std::max(kFloor, (1.f - sum) / static_cast<float>(C - k));
    for (int j = 0; j < C; ++j)
      if (row[j] == 0) row[j] = rest;
  }
  return c;
}

Feedback get(const fb::Feedback& m) {
  Feedback out;
  out.camera_id = m.camera_id() ? m.camera_id()->str() : "";
  out.sensor_stamp = m.sensor_stamp();
  out.predicted_delay = m.predicted_delay();
  if (!finite(m.predicted_delay())) throw Invalid{"Feedback: non-finite predicted_delay"};
  if (m.persons())
    for (const auto* p : *m.persons()) {
      FeedbackPerson q;
      q.track_id = p->track_id();
      q.box = box4(p->box());
      if (p->joints() && p->joints_q()) throw Invalid{"Feedback: a person with both joint records"};
      if (p->joints()) {
        if (p->joints()->size() > kNumJoints) throw Invalid{"Feedback: more joints than joint slots"};
        for (flatbuffers::uoffset_t j = 0; j < p->joints()->size(); ++j) {
          const fb::FeedbackJoint25D* k = p->joints()->Get(j);
          for (float x : {k->x(), k->y(), k->cxx(), k->cxy(), k->cyy(), k->score()})
            if (!finite(x)) throw Invalid{"Feedback: non-finite joint"};
          q.joints[j].px = {k->x(), k->y()};
          q.joints[j].cov = cov2(k->cxx(), k->cxy(), k->cyy());
          q.joints[j].score = k->score();
          q.joints[j].occluded = k->occluded();
        }
      }
      if (p->joints_q()) {
        if (p->joints_q()->size() > kNumJoints) throw Invalid{"Feedback: more joints than joint slots"};
        for (flatbuffers::uoffset_t j = 0; j < p->joints_q()->size(); ++j) {
          const fb::FeedbackJoint25DQ* k = p->joints_q()->Get(j);
          q.joints[j].px = Eigen::Vector2d(k->x(), k->y()) * kPixelStep;
          q.joints[j].cov = checked_half_cov(*k, "Feedback", "joint");
          q.joints[j].score = k->score() / 255.0;
          q.joints[j].occluded = k->flags() & 1u;
        }
      }
      out.persons.push_back(q);
    }
  return out;
}

Persons3D get(const fb::Persons3D& m) {
  Persons3D out;
  out.stamp = m.stamp();
  if (m.persons())
    for (const auto* p : *m.persons()) {
      Person3D q;
      q.id = p->id();
      q.score = p->score();
      q.views = p->views();
      if (p->joints()) {
        if (p->joints()->size() > kNumJoints) throw Invalid{"Persons3D: more joints than joint slots"};
        for (flatbuffers::uoffset_t j = 0; j < p->joints()->size(); ++j) {
          const fb::Joint3D* k = p->joints()->Get(j);
          for (float x : {k->x(), k->y(), k->z(), k->cxx(), k->cxy(), k->cxz(), k->cyy(), k->cyz(), k->czz(), k->conf()})
            if (!finite(x)) throw Invalid{"Persons3D: non-finite joint"};
          Joint3D& o = q.joints[j];
          o.pos = {k->x(), k->y(), k->z()};
          o.cov << k->cxx(), k->cxy(), k->cxz(), k->cxy(), k->cyy(), k->cyz(), k->cxz(), k->cyz(), k->czz();
          o.conf = k->conf();
          o.carried = k->carried();
        }
      }
      out.persons.push_back(q);
    }
  return out;
}

std::vector<map::OutputVoxel> voxels(const flatbuffers::Vector<const fb::Voxel*>* vs) {
  std::vector<map::OutputVoxel> out;
  if (!vs) return out;
  out.reserve(vs->size());
  for (const fb::Voxel* v : *vs) {
    if (!finite(v->x()) || !finite(v->y()) || !finite(v->z()) || !finite(v->prob()))
      throw Invalid{"MapUpdate: non-finite voxel"};
    out.push_back({v->key(), {v->x(), v->y(), v->z()}, v->cls(), v->prob(), v->prior()});
  }
  return out;
}

map::MapUpdate get(const fb::MapUpdate& m) {
  map::MapUpdate out;
  out.stamp = m.stamp();
  out.voxels = voxels(m.voxels());
  out.changed = voxels(m.changed());
  if (m.removed()) out.removed.assign(m.removed()->begin(), m.removed()->end());
  return out;
}

}  // namespace

const char* to_string(MessageKind kind) {
  switch (kind) {
    case MessageKind::kPoses: return "poses";
    case MessageKind::kCloud: return "cloud";
    case MessageKind::kFeedback: return "feedback";
    case MessageKind::kPersons: return "persons";
    case MessageKind::kMap: return "map";
  }
  return "?";
}

int cloud_bytes_per_point(int num_classes, int top_k) {
  return top_k >= num_classes ? 6 + num_classes : 6 + 2 * top_k;
}

float quantised_prob(float p) {
  return std::max(0.5f, static_cast<float>(std::lround(std::clamp(p, 0.f, 1.f) * 255.f))) / 255.f;
}

namespace {
Bytes encode_with(const Body& body, const Header& header, const CodecOptions& options, bool force_defaults) {
  FlatBufferBuilder b(1024);
  b.ForceDefaults(force_defaults);
  auto [type, offset] = std::visit(
      [&](const auto& m) -> std::pair<fb::Body, flatbuffers::Offset<void>> {
        using T = std::decay_t<decltype(m)>;
        const auto o = put(b, m, options).Union();
        if constexpr (std::is_same_v<T, PoseView>) return {fb::Body_Pose25DList, o};
        if constexpr (std::is_same_v<T, SemanticCloud>) return {fb::Body_SemanticCloud, o};
        if constexpr (std::is_same_v<T, Feedback>) return {fb::Body_Feedback, o};
        if constexpr (std::is_same_v<T, Persons3D>) return {fb::Body_Persons3D, o};
        return {fb::Body_MapUpdate, o};
      },
      body);
  fb::FinishEnvelopeBuffer(b, fb::CreateEnvelope(b, header.seq, header.sent, type, offset));
  return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}
}  // namespace

Bytes encode(const Body& body, const Header& header, const CodecOptions& options) {
  return encode_with(body, header, options, false);
}

Bytes encode_restampable(const Body& body, const CodecOptions& options) { return encode_with(body, {}, options, true); }

bool restamp(std::span<std::uint8_t> bytes, const Header& header, Stamp stamp, std::optional<double> feedback_delay) {
  if (bytes.size() < 8 || !fb::EnvelopeBufferHasIdentifier(bytes.data())) return false;
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!fb::VerifyEnvelopeBuffer(verifier)) return false;
  auto* e = flatbuffers::GetMutableRoot<flatbuffers::Table>(bytes.data());
  const auto* env = fb::GetEnvelope(bytes.data());
  auto* body = const_cast<flatbuffers::Table*>(static_cast<const flatbuffers::Table*>(env->body()));
  if (!body) return false;
  flatbuffers::voffset_t field = 0;
  switch (env->body_type()) {
    case fb::Body_Pose25DList: field = fb::Pose25DList::VT_STAMP; break;
    case fb::Body_SemanticCloud: field = fb::SemanticCloud::VT_STAMP; break;
    case fb::Body_Feedback: field = fb::Feedback::VT_SENSOR_STAMP; break;
    case fb::Body_Persons3D: field = fb::Persons3D::VT_STAMP; break;
    case fb::Body_MapUpdate: field = fb::MapUpdate::VT_STAMP; break;
    default: return false;
  }
  const bool delay = feedback_delay && env->body_type() == fb::Body_Pose25DList;
  if (feedback_delay && (!delay || !std::isfinite(*feedback_delay))) return false;
  // Every field present (forced defaults) or nothing is written.
  if (!e->GetAddressOf(fb::Envelope::VT_SEQ) || !e->GetAddressOf(fb::Envelope::VT_SENT) || !body->GetAddressOf(field) ||
      (delay && !body->GetAddressOf(fb::Pose25DList::VT_FEEDBACK_DELAY)))
    return false;
  e->SetField<std::uint64_t>(fb::Envelope::VT_SEQ, header.seq);
  e->SetField<std::int64_t>(fb::Envelope::VT_SENT, header.sent);
  body->SetField<std::int64_t>(field, stamp);
  if (delay) body->SetField<float>(fb::Pose25DList::VT_FEEDBACK_DELAY, f(*feedback_delay));
  return true;
}

std::optional<Message> decode(std::span<const std::uint8_t> bytes, std::string* why, const CodecOptions& options) {
  auto fail = [&](const std::string& reason) -> std::optional<Message> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (bytes.size() < 8) return fail("shorter than a FlatBuffer header");
  if (!fb::EnvelopeBufferHasIdentifier(bytes.data())) return fail("wrong file identifier (not an edgescene message)");
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!fb::VerifyEnvelopeBuffer(verifier)) return fail("FlatBuffers verifier rejected the buffer");
  const fb::Envelope* e = fb::GetEnvelope(bytes.data());
  if (!e->body()) return fail("message without a body");
  Message m;
  m.header = {e->seq(), e->sent()};
  try {
    switch (e->body_type()) {
      case fb::Body_Pose25DList: m.body = get(*e->body_as_Pose25DList()); break;
      case fb::Body_SemanticCloud: m.body = get(*e->body_as_SemanticCloud(), options); break;
      case fb::Body_Feedback: m.body = get(*e->body_as_Feedback()); break;
      case fb::Body_Persons3D: m.body = get(*e->body_as_Persons3D()); break;
      case fb::Body_MapUpdate: m.body = get(*e->body_as_MapUpdate()); break;
      default: return fail("unknown or empty message body");
    }
  } catch (const Invalid& x) {
    return fail(x.why);
  }
  return m;
}

}  // namespace edgescene::net
