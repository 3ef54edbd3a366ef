#pragma once
// Recorder / replayer: every message of a run, as it arrived (topic + the exact payload bytes) with its
// arrival time, in one file, so a run can be re-evaluated without the sensors.
//
// File layout (little-endian), version 2: magic "ESREC002", then records, each
//   u32 sync word 0x3252E5E5 ("\xE5\xE5R2"), u32 body bytes, u32 CRC-32 of (body bytes, body),
//   body: i64 t_ns (arrival, since the recording started), u32 topic bytes, topic, u32 payload bytes, payload.
// A record whose sync word, length or CRC is wrong is skipped: the reader scans forward to the next
// sync word whose record checks out, so a damaged record costs that record only (counted in
// damaged()). A damaged or partial last record (killed recorder) ends the replay cleanly (torn()).
// Version 1 files ("ESREC001": records without sync word and CRC) are still read, without resync:
// there a corrupt length ends the replay (torn()), as it always did.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/stamp.hpp"
#include "net/transport.hpp"

namespace edgescene::net {

struct Record {
  Stamp t = 0;  ///< ns since the recording started
  Received message;
};

class Recorder {
 public:
  /// Throws std::runtime_error when the file cannot be created.
  explicit Recorder(const std::filesystem::path& path);
  ~Recorder();
  void write(Stamp t, const Received& message);
  void flush();
  long records() const { return records_; }

 private:
  std::FILE* file_ = nullptr;
  long records_ = 0;
};

class RecordReader {
 public:
  /// Throws std::runtime_error (naming the file) when it is missing or not a recording.
  explicit RecordReader(const std::filesystem::path& path);
  ~RecordReader();
  /// The next intact record, nullopt at the end (or at a torn last record: torn() is then true).
  std::optional<Record> next();
  bool torn() const { return torn_; }
  /// Damaged records skipped before an intact one (consecutive ones told apart by their own framing; a
  /// stretch whose framing is lost counts as one), and their bytes.
  long damaged() const { return damaged_; }
  long skipped_bytes() const { return skipped_bytes_; }
  int version() const { return version_; }

 private:
  std::optional<Record> next_v1();
  std::optional<Record> read_framed(long at);  ///< the v2 record starting at byte `at`, when intact
  long records_between(long from, long to);    ///< damaged records in [from, to), by their headers
  std::FILE* file_ = nullptr;
  int version_ = 2;
  long size_ = 0;
  bool torn_ = false;
  long damaged_ = 0, skipped_bytes_ = 0;
};

}  // namespace edgescene::net
