// Hostile but verifiable buffers (what the codec fuzz target found): non-finite values that only
// appear after decoding, ids that are not UTF-8, too long or hold control characters, 8-byte vectors
// at 4-byte-aligned addresses, and restamp on buffers it must refuse. Each rejection has its reason.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

#include "messages_generated.h"  // to build malformed-but-verifiable buffers
#include "net/codec.hpp"
#include "net/wire_id.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

Bytes finished(flatbuffers::FlatBufferBuilder& b, fb::Body type, flatbuffers::Offset<void> body) {
  fb::FinishEnvelopeBuffer(b, fb::CreateEnvelope(b, 3, 4, type, body));
  return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}

Bytes cloud_with_scale(float scale, std::int16_t q) {
  flatbuffers::FlatBufferBuilder b;
  std::vector<fb::Point16> pts{fb::Point16(q, 1, -q)};
  auto id = b.CreateString("cam_00");
  auto p = b.CreateVectorOfStructs(pts);
  auto pr = b.CreateVector(std::vector<std::uint8_t>{200});
  auto cl = b.CreateVector(std::vector<std::uint8_t>{4});
  return finished(b, fb::Body_SemanticCloud, fb::CreateSemanticCloud(b, id, 1, 16, scale, p, pr, 1, cl).Union());
}

std::optional<DecodeReason> rejection(const Bytes& bytes) {
  DecodeError error;
  if (decode(bytes, error)) return std::nullopt;
  EXPECT_FALSE(error.detail.empty());
  return error.reason;
}

// scale is finite and positive, but 32767 × 3e38 is not: the points must not come back as ±inf.
TEST(CodecHostile, CloudWhosePointsOverflowToInfinityIsRejected) {
  EXPECT_EQ(rejection(cloud_with_scale(0.001f, 32767)), std::nullopt);  // the valid reference
  EXPECT_EQ(rejection(cloud_with_scale(3e38f, 32767)), DecodeReason::kNonFinite);
  EXPECT_EQ(rejection(cloud_with_scale(3e38f, 0)), DecodeReason::kNonFinite);       // the scale alone decides
  EXPECT_EQ(rejection(cloud_with_scale(FLT_MAX / 32768.f, -32768)), std::nullopt);  // the largest safe scale
  EXPECT_EQ(rejection(cloud_with_scale(std::numeric_limits<float>::infinity(), 1)), DecodeReason::kNonFinite);
  EXPECT_EQ(rejection(cloud_with_scale(-1.f, 1)), DecodeReason::kInconsistent);
  // encode refuses what decode would: a non-finite point, or one beyond the float range of int16 × scale.
  SemanticCloud c;
  c.push_back_label({std::nanf(""), 0, 0}, 1, 0.9f);
  EXPECT_THROW(encode(c), std::invalid_argument);
  c.points[0] = {FLT_MAX, 0, 0};
  EXPECT_THROW(encode(c), std::invalid_argument);
}

TEST(CodecHostile, NonFiniteBoxesAndScoresAreRejected) {
  auto pose = [](float score, float box_x) {
    flatbuffers::FlatBufferBuilder b;
    const fb::Box4 box(box_x, 0, 10, 10);
    auto person = fb::CreatePerson25D(b, &box, score, -1);
    auto persons = b.CreateVector(std::vector{person});
    return finished(b, fb::Body_Pose25DList,
                    fb::CreatePose25DList(b, b.CreateString("cam_00"), 1, -1.f, persons).Union());
  };
  EXPECT_EQ(rejection(pose(0.5f, 1)), std::nullopt);
  EXPECT_EQ(rejection(pose(std::nanf(""), 1)), DecodeReason::kNonFinite);
  EXPECT_EQ(rejection(pose(0.5f, -std::numeric_limits<float>::infinity())), DecodeReason::kNonFinite);
}

Bytes pose_list_with_id(const std::string& id) {
  flatbuffers::FlatBufferBuilder b;
  auto s = b.CreateString(id.data(), id.size());
  return finished(b, fb::Body_Pose25DList, fb::CreatePose25DList(b, s, 1).Union());
}
Bytes feedback_with_id(const std::string& id) {
  flatbuffers::FlatBufferBuilder b;
  auto s = b.CreateString(id.data(), id.size());
  return finished(b, fb::Body_Feedback, fb::CreateFeedback(b, s, 1, 0.1f).Union());
}
Bytes cloud_with_id(const std::string& id) {
  flatbuffers::FlatBufferBuilder b;
  auto s = b.CreateString(id.data(), id.size());
  return finished(b, fb::Body_SemanticCloud, fb::CreateSemanticCloud(b, s, 1, 16, 0.001f, 0, 0, 16).Union());
}

TEST(CodecHostile, CameraIdsAreCheckedWithTheirReasons) {
  for (auto make : {pose_list_with_id, feedback_with_id, cloud_with_id}) {
    EXPECT_EQ(rejection(make("cam_07")), std::nullopt);
    EXPECT_EQ(rejection(make("")), std::nullopt);                              // absent
    EXPECT_EQ(rejection(make("kamera_\xc3\xbc \xe2\x82\xac")), std::nullopt);  // "kamera_ü €": UTF-8, printable
    EXPECT_EQ(rejection(make(std::string(64, 'a'))), std::nullopt);            // at the limit
    EXPECT_EQ(rejection(make(std::string(65, 'a'))), DecodeReason::kIdTooLong);
    EXPECT_EQ(rejection(make(std::string(100000, 'a'))), DecodeReason::kIdTooLong);
    EXPECT_EQ(rejection(make("cam_\xff")), DecodeReason::kIdInvalidUtf8);
    EXPECT_EQ(rejection(make("cam_\xc3")), DecodeReason::kIdInvalidUtf8);          // truncated sequence
    EXPECT_EQ(rejection(make("cam_\xc0\xaf")), DecodeReason::kIdInvalidUtf8);      // overlong '/'
    EXPECT_EQ(rejection(make("cam_\xed\xa0\x80")), DecodeReason::kIdInvalidUtf8);  // a UTF-16 surrogate
    EXPECT_EQ(rejection(make("cam\n00")), DecodeReason::kIdControlChar);
    EXPECT_EQ(rejection(make(std::string("cam\0", 4) + "00")), DecodeReason::kIdControlChar);
    EXPECT_EQ(rejection(make("cam\x7f")), DecodeReason::kIdControlChar);
    EXPECT_EQ(rejection(make("cam\xc2\x85")), DecodeReason::kIdControlChar);  // U+0085 (C1 NEL)
  }
  CodecOptions strict;
  strict.max_id_bytes = 4;
  DecodeError error;
  EXPECT_FALSE(decode(pose_list_with_id("cam_0"), error, strict));
  EXPECT_EQ(error.reason, DecodeReason::kIdTooLong);
  EXPECT_EQ(error.name(), "id_too_long");
  EXPECT_EQ(error.detail.find("cam_0"), std::string::npos);  // the wire's bytes are not echoed
}

// A MapUpdate whose `removed` (8-byte keys) starts at an address ≡ 4 (mod 8): the verifier only checks
// the 4-byte length prefix. The builder lays the keys out as pairs of uint32 halves to get there.
Bytes map_with_removed_at_offset(const std::vector<std::uint64_t>& keys, int pad) {
  flatbuffers::FlatBufferBuilder b;
  for (int i = 0; i < pad; ++i) b.PushElement<std::uint32_t>(0);
  b.StartVector(keys.size() * 2, sizeof(std::uint32_t));
  for (auto k = keys.rbegin(); k != keys.rend(); ++k) {  // back to front: high half first
    b.PushElement(static_cast<std::uint32_t>(*k >> 32));
    b.PushElement(static_cast<std::uint32_t>(*k));
  }
  const flatbuffers::Offset<flatbuffers::Vector<std::uint64_t>> removed(b.EndVector(keys.size()));
  return finished(b, fb::Body_MapUpdate, fb::CreateMapUpdate(b, 5, 0, 0, removed).Union());
}

TEST(CodecHostile, MisalignedRemovedKeysDecodeCorrectly) {
  const std::vector<std::uint64_t> keys{0x0123456789abcdefull, 42, ~0ull};
  bool misaligned_seen = false;
  for (int pad = 0; pad < 2; ++pad) {
    const Bytes bytes = map_with_removed_at_offset(keys, pad);  // std::vector data: 16-byte aligned
    const auto* removed = fb::GetEnvelope(bytes.data())->body_as_MapUpdate()->removed();
    ASSERT_TRUE(removed);
    misaligned_seen |= reinterpret_cast<std::uintptr_t>(removed->Data()) % 8 == 4;
    DecodeError error;
    const auto m = decode(bytes, error);
    ASSERT_TRUE(m) << error.detail;
    EXPECT_EQ(std::get<map::MapUpdate>(m->body).removed, keys);
  }
  EXPECT_TRUE(misaligned_seen);  // one of the two paddings put the keys at 4 (mod 8)
}

// The same message at an odd address decodes the same (decode copies it to aligned memory first).
TEST(CodecHostile, MisalignedBuffersDecodeTheSame) {
  map::MapUpdate m;
  m.stamp = 8;
  m.voxels.push_back({99, {1, 2, 3}, 4, 0.5f, false});
  m.removed = {7, 9};
  const Bytes bytes = encode(m, Header{2, 3});
  std::vector<std::uint8_t> shifted(bytes.size() + 1);
  std::memcpy(shifted.data() + 1, bytes.data(), bytes.size());
  const auto a = decode(std::span<const std::uint8_t>(shifted.data() + 1, bytes.size()));
  ASSERT_TRUE(a);
  const auto& n = std::get<map::MapUpdate>(a->body);
  EXPECT_EQ(n.removed, m.removed);
  ASSERT_EQ(n.voxels.size(), 1u);
  EXPECT_EQ(n.voxels[0].key, 99u);
  EXPECT_EQ(a->header.seq, 2u);
}

// restamp writes in place: on anything but a whole, aligned encode_restampable buffer it refuses and
// touches nothing, neither inside the span nor past it.
TEST(CodecHostile, RestampRefusesShortMisalignedAndOutOfRangeInput) {
  PoseView v;
  v.camera_id = "cam_01";
  const Bytes good = encode_restampable(v);
  constexpr std::uint8_t kGuard = 0xa5;
  std::vector<std::uint8_t> arena(good.size() + 64, kGuard);
  for (std::size_t n = 0; n < good.size(); ++n) {  // every truncation, at an aligned address
    std::fill(arena.begin(), arena.end(), kGuard);
    std::memcpy(arena.data(), good.data(), n);
    EXPECT_FALSE(restamp(std::span(arena.data(), n), Header{1, 2}, 3)) << n;
    EXPECT_TRUE(std::equal(good.begin(), good.begin() + n, arena.begin())) << n;
    EXPECT_TRUE(std::all_of(arena.begin() + n, arena.end(), [](auto x) { return x == kGuard; })) << n;
  }
  // The whole buffer at an address ≡ 1 (mod 8): the verifier's alignment checks would not hold there.
  std::fill(arena.begin(), arena.end(), kGuard);
  std::memcpy(arena.data() + 1, good.data(), good.size());
  EXPECT_FALSE(restamp(std::span(arena.data() + 1, good.size()), Header{1, 2}, 3));
  EXPECT_TRUE(std::equal(good.begin(), good.end(), arena.begin() + 1));
  // A delay that float cannot hold is refused, not written as inf.
  Bytes copy = good;
  EXPECT_FALSE(restamp(copy, Header{1, 2}, 3, 1e300));
  EXPECT_EQ(copy, good);
  EXPECT_TRUE(restamp(copy, Header{1, 2}, 3, 0.5));
}

// A verifiable buffer whose Envelope.sent field lies over the body table's vtable offset (the input the
// fuzz target found). Writing `sent` first re-pointed the body at a vtable of whatever followed, and the
// stamp went up to 64 KiB past the buffer. restamp must refuse such aliasing and write nothing.
TEST(CodecHostile, RestampRefusesAFieldAliasingTheBodysVtableOffset) {
  PoseView v;
  v.camera_id = "cam_02";
  Bytes buffer = encode_restampable(v);
  std::uint8_t* buf = buffer.data();
  const auto env = flatbuffers::ReadScalar<flatbuffers::uoffset_t>(buf);
  const auto env_vtable = env - flatbuffers::ReadScalar<flatbuffers::soffset_t>(buf + env);
  const auto body = static_cast<std::size_t>(static_cast<const std::uint8_t*>(fb::GetEnvelope(buf)->body()) - buf);
  ASSERT_GT(body, env);
  const std::size_t sent_at = body & ~std::size_t{7};  // 8-aligned, covering the body's 4-byte soffset
  flatbuffers::WriteScalar<flatbuffers::voffset_t>(buf + env_vtable + fb::Envelope::VT_SENT,
                                                   static_cast<flatbuffers::voffset_t>(sent_at - env));
  flatbuffers::Verifier verifier(buf, buffer.size());
  ASSERT_TRUE(fb::VerifyEnvelopeBuffer(verifier));  // still a valid buffer: the verifier cannot see aliasing

  // A `sent` whose both halves point the body's vtable into the guard bytes after the buffer.
  constexpr std::uint8_t kGuard = 0xa5;
  std::vector<std::uint8_t> arena(buffer.size() + 65536 + 64, kGuard);
  std::memcpy(arena.data(), buffer.data(), buffer.size());
  const auto s = static_cast<std::uint32_t>(-static_cast<std::int32_t>(buffer.size() - body + 16));
  const Header hostile{1, static_cast<std::int64_t>((std::uint64_t{s} << 32) | s)};
  EXPECT_FALSE(restamp(std::span(arena.data(), buffer.size()), hostile, 99));
  EXPECT_TRUE(std::equal(buffer.begin(), buffer.end(), arena.begin()));
  EXPECT_TRUE(std::all_of(arena.begin() + static_cast<std::ptrdiff_t>(buffer.size()), arena.end(),
                          [](auto x) { return x == kGuard; }));
}

TEST(CodecHostile, EveryRejectionHasANamedReason) {
  std::set<std::string_view> names;
  for (DecodeReason r : all_decode_reasons()) names.insert(to_string(r));
  EXPECT_EQ(names.size(), kNumDecodeReasons);
  EXPECT_EQ(names.count("unknown"), 0u);
  EXPECT_EQ(rejection(Bytes{1, 2, 3}), DecodeReason::kTooShort);
  EXPECT_EQ(rejection(Bytes(64, 0x11)), DecodeReason::kNotEdgescene);
  Bytes truncated = encode(PoseView{});
  truncated.resize(truncated.size() - 4);
  EXPECT_EQ(rejection(truncated), DecodeReason::kMalformed);
  std::string why;
  EXPECT_FALSE(decode(pose_list_with_id("cam\n"), &why));  // the string API keeps the detail
  EXPECT_NE(why.find("control character"), std::string::npos);
  EXPECT_FALSE(valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_TRUE(valid_utf8("\xf0\x9f\x98\x80"));   // U+1F600
}

// The fuzz target's committed seeds (scripts/fuzz --write-corpus) still decode with this schema and
// cover every message type; a schema change that breaks them shows here, not as a weaker fuzz run.
TEST(CodecHostile, FuzzSeedCorpusDecodesAndCoversEveryMessageType) {
  const auto dir = test::source_dir() / "fuzz" / "corpus" / "codec";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::set<MessageKind> kinds;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    const Bytes bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    DecodeError error;
    const auto m = decode(bytes, error);
    ASSERT_TRUE(m) << entry.path() << ": " << error.detail;
    kinds.insert(m->kind());
    ++files;
  }
  EXPECT_GE(files, 30);
  EXPECT_EQ(kinds.size(), 5u);
}

}  // namespace
}  // namespace edgescene::net
