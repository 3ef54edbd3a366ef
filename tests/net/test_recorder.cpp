// Recordings survive damage: a flipped byte (payload, length, sync word, CRC) costs its record only and
// is counted; a torn tail ends cleanly; version 1 files still read; a newer version is refused by name.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "net/recorder.hpp"
#include "recording_test_util.hpp"
#include "test_data.hpp"

namespace edgescene::net {
namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) { return ::edgescene::test::temp_path("test_recorder", name); }

std::vector<Record> sample(int n) {
  std::vector<Record> out;
  for (int i = 0; i < n; ++i) {
    Record r;
    r.t = 1000 * i;
    r.message.topic = (i % 3 ? "poses/cam_0" : "cloud/cam_0") + std::to_string(i % 4);
    r.message.payload.resize(50 + 37 * i);
    for (std::size_t k = 0; k < r.message.payload.size(); ++k)
      r.message.payload[k] = static_cast<std::uint8_t>(k * 7 + i);
    out.push_back(r);
  }
  return out;
}

void write_all(const fs::path& f, const std::vector<Record>& records) {
  Recorder rec(f);
  for (const Record& r : records) rec.write(r.t, r.message);
}

std::vector<Record> read_all(const fs::path& f, long* damaged = nullptr, bool* torn = nullptr) {
  RecordReader rd(f);
  std::vector<Record> out;
  while (auto r = rd.next()) out.push_back(std::move(*r));
  if (damaged) *damaged = rd.damaged();
  if (torn) *torn = rd.torn();
  return out;
}

std::vector<std::uint8_t> slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void dump(const fs::path& f, const std::vector<std::uint8_t>& b) {
  std::ofstream(f, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

bool same(const Record& a, const Record& b) {
  return a.t == b.t && a.message.topic == b.message.topic && a.message.payload == b.message.payload;
}

TEST(Recorder, FlippedBytesCostTheirRecordOnly) {
  const std::vector<Record> records = sample(40);
  const fs::path f = tmp("flip.esrec");
  write_all(f, records);
  std::vector<std::uint8_t> bytes = slurp(f);
  const std::vector<recording_test::RecordSpan> spans = recording_test::record_spans(bytes);
  ASSERT_EQ(spans.size(), records.size());
  // One damage of each kind, each in its own record: payload, body length, sync word, CRC, timestamp,
  // a burst of 30 bytes across a payload, and two payloads in a row (two records, not one).
  struct Damage {
    int record;
    std::size_t offset;  // from the record's first byte
    int bytes;
  };
  const std::vector<Damage> damage{
      {3, 12 + 16 + 20, 1}, {7, 5, 1}, {11, 1, 1}, {15, 9, 1}, {19, 14, 1}, {30, 12 + 20, 30}, {34, 12 + 16 + 20, 1},
      {35, 12 + 16 + 20, 1}};
  for (const Damage& d : damage)
    for (int k = 0; k < d.bytes; ++k) bytes[spans[d.record].offset + d.offset + k] ^= 0x5A;
  dump(f, bytes);
  long damaged = 0;
  bool torn = true;
  const std::vector<Record> got = read_all(f, &damaged, &torn);
  EXPECT_EQ(damaged, static_cast<long>(damage.size()));
  EXPECT_FALSE(torn);
  std::vector<Record> expected;
  for (int i = 0; i < static_cast<int>(records.size()); ++i)
    if (std::none_of(damage.begin(), damage.end(), [i](const Damage& d) { return d.record == i; }))
      expected.push_back(records[i]);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(same(got[i], expected[i])) << i;
  fs::remove(f);
}

TEST(Recorder, DamagedOrTornTailEndsCleanly) {
  const std::vector<Record> records = sample(5);
  const fs::path f = tmp("tail.esrec");
  write_all(f, records);
  fs::resize_file(f, fs::file_size(f) - 10);  // a recorder killed mid-write
  bool torn = false;
  long damaged = -1;
  EXPECT_EQ(read_all(f, &damaged, &torn).size(), 4u);
  EXPECT_TRUE(torn);
  EXPECT_EQ(damaged, 0);
  // The last record's payload damaged: the same.
  write_all(f, records);
  auto bytes = slurp(f);
  bytes[bytes.size() - 3] ^= 1;
  dump(f, bytes);
  EXPECT_EQ(read_all(f, &damaged, &torn).size(), 4u);
  EXPECT_TRUE(torn);
  fs::remove(f);
}

TEST(Recorder, ReadsVersionOneAndRefusesOthersByName) {
  const fs::path f = tmp("v1.esrec");
  {  // version 1: magic, then i64 t, u32 topic bytes, topic, u32 payload bytes, payload
    std::ofstream o(f, std::ios::binary);
    o.write("ESREC001", 8);
    const std::int64_t t = 42;
    const std::string topic = "poses/cam_03";
    const std::uint32_t tl = topic.size(), pl = 3;
    o.write(reinterpret_cast<const char*>(&t), 8).write(reinterpret_cast<const char*>(&tl), 4).write(topic.data(), tl);
    o.write(reinterpret_cast<const char*>(&pl), 4).write("\x01\x02\x03", 3);
  }
  RecordReader rd(f);
  EXPECT_EQ(rd.version(), 1);
  auto r = rd.next();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->t, 42);
  EXPECT_EQ(r->message.topic, "poses/cam_03");
  EXPECT_EQ(r->message.payload, (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_FALSE(rd.next());
  EXPECT_FALSE(rd.torn());
  std::ofstream(f, std::ios::binary) << "ESREC009 and more";
  try {
    RecordReader newer(f);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("newer format"), std::string::npos) << e.what();
  }
  try {
    RecordReader missing(f.string() + ".missing");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(".missing"), std::string::npos) << e.what();
  }
  fs::remove(f);
}

}  // namespace
}  // namespace edgescene::net
