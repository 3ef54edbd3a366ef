#include "net/codec.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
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
      kps.emplace_back(f(k.px.x()), f(k.px.y()), f(k.conf), f(k.cov(0, 0)), f(k.cov(0, 1)), f(k.cov(1, 1)), f(k.depth),
                       f(k.depth_sigma), k.occluded);
    persons.push_back(fb::CreatePerson25D(b, &bx, f(p.score), p.track_id, b.CreateVectorOfStructs(kps)));
  }
  return fb::CreatePose25DList(b, b.CreateString(v.camera_id), v.stamp, f(v.feedback_delay), b.CreateVector(persons));
}

std::uint8_t q8(float p) { return static_cast<std::uint8_t>(std::lround(std::clamp(p, 0.f, 1.f) * 255.f)); }

Offset<fb::SemanticCloud> put(FlatBufferBuilder& b, const SemanticCloud& c, const CodecOptions& o) {
  float max_abs = 0;
  for (const auto& p : c.points) {
    if (!p.allFinite()) throw std::invalid_argument("encode: SemanticCloud with a non-finite point");
    max_abs = std::max(max_abs, p.cwiseAbs().maxCoeff());
  }
  const float step = std::max(f(o.cloud_step), max_abs / 32767.f);
  // decode() refuses a scale whose int16 multiples overflow float: so does encode (points beyond ≈ 1e38 m).
  if (!(step <= FLT_MAX / 32768.f)) throw std::invalid_argument("encode: SemanticCloud point beyond the float range");
  const int C = c.num_classes;
  const int k = std::clamp(o.cloud_top_k, 1, std::max(1, C));
  const bool all = k >= C;
  if (!c.consistent())
    throw std::invalid_argument("encode: SemanticCloud probs do not hold points × num_classes values");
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

}  // namespace

const char* to_string(MessageKind kind) {
  switch (kind) {
    case MessageKind::kPoses:
      return "poses";
    case MessageKind::kCloud:
      return "cloud";
    case MessageKind::kFeedback:
      return "feedback";
    case MessageKind::kPersons:
      return "persons";
    case MessageKind::kMap:
      return "map";
  }
  return "?";
}

int cloud_bytes_per_point(int num_classes, int top_k) { return top_k >= num_classes ? 6 + num_classes : 6 + 2 * top_k; }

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

namespace {
struct Region {
  std::uint8_t* at;
  std::size_t size;
};
bool overlap(const Region& a, const Region& b) { return a.at < b.at + b.size && b.at < a.at + a.size; }
// A verified table's soffset to its vtable, and the vtable itself.
Region table_header(flatbuffers::Table* t) {
  return {reinterpret_cast<std::uint8_t*>(t), sizeof(flatbuffers::soffset_t)};
}
Region vtable(flatbuffers::Table* t) {
  auto* data = reinterpret_cast<std::uint8_t*>(t);
  auto* vt = data - flatbuffers::ReadScalar<flatbuffers::soffset_t>(data);
  return {vt, flatbuffers::ReadScalar<flatbuffers::voffset_t>(vt)};
}
}  // namespace

bool restamp(std::span<std::uint8_t> bytes, const Header& header, Stamp stamp, std::optional<double> feedback_delay) {
  // Aligned like every std::vector's data: the verifier's alignment checks are relative to the start.
  if (bytes.size() < 8 || reinterpret_cast<std::uintptr_t>(bytes.data()) % 8 != 0 ||
      !fb::EnvelopeBufferHasIdentifier(bytes.data()))
    return false;
  flatbuffers::Verifier verifier(bytes.data(), bytes.size());
  if (!fb::VerifyEnvelopeBuffer(verifier)) return false;
  auto* e = flatbuffers::GetMutableRoot<flatbuffers::Table>(bytes.data());
  const auto* env = fb::GetEnvelope(bytes.data());
  auto* body = const_cast<flatbuffers::Table*>(static_cast<const flatbuffers::Table*>(env->body()));
  if (!body) return false;
  flatbuffers::voffset_t field = 0;
  switch (env->body_type()) {
    case fb::Body_Pose25DList:
      field = fb::Pose25DList::VT_STAMP;
      break;
    case fb::Body_SemanticCloud:
      field = fb::SemanticCloud::VT_STAMP;
      break;
    case fb::Body_Feedback:
      field = fb::Feedback::VT_SENSOR_STAMP;
      break;
    case fb::Body_Persons3D:
      field = fb::Persons3D::VT_STAMP;
      break;
    case fb::Body_MapUpdate:
      field = fb::MapUpdate::VT_STAMP;
      break;
    default:
      return false;
  }
  const bool delay = feedback_delay && env->body_type() == fb::Body_Pose25DList;
  if (feedback_delay && (!delay || !(std::abs(*feedback_delay) <= FLT_MAX))) return false;  // also NaN
  // Every address is taken before the first write: the verifier's checks hold for the buffer as it was,
  // and in a hostile buffer one field may alias another table's vtable offset, so writing it first
  // would send the next write anywhere (the codec fuzz target found that). Every field present (forced
  // defaults), none overlapping another or either table's metadata, or nothing is written.
  const Region writes[] = {{e->GetAddressOf(fb::Envelope::VT_SEQ), 8},
                           {e->GetAddressOf(fb::Envelope::VT_SENT), 8},
                           {body->GetAddressOf(field), 8},
                           {delay ? body->GetAddressOf(fb::Pose25DList::VT_FEEDBACK_DELAY) : nullptr, 4}};
  const std::size_t n = delay ? 4 : 3;
  const Region meta[] = {table_header(e), vtable(e), table_header(body), vtable(body)};
  for (std::size_t i = 0; i < n; ++i) {
    if (!writes[i].at) return false;
    for (std::size_t j = 0; j < i; ++j)
      if (overlap(writes[i], writes[j])) return false;
    for (const Region& m : meta)
      if (overlap(writes[i], m)) return false;
  }
  flatbuffers::WriteScalar<std::uint64_t>(writes[0].at, header.seq);
  flatbuffers::WriteScalar<std::int64_t>(writes[1].at, header.sent);
  flatbuffers::WriteScalar<std::int64_t>(writes[2].at, stamp);
  if (delay) flatbuffers::WriteScalar<float>(writes[3].at, f(*feedback_delay));
  return true;
}

}  // namespace edgescene::net
