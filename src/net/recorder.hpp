#pragma once
// Recorder / replayer: every message of a run, as it arrived (topic + the exact payload bytes) with its
// arrival time, in one file, so a run can be re-evaluated without the sensors.
//
// File layout (little-endian): magic "ESREC001", then records: i64 t_ns (arrival, since the recording
// started), u32 topic bytes, topic, u32 payload bytes, payload. A torn last record (killed recorder) is
// detected and ends the replay cleanly.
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
  /// Throws std::runtime_error when the file is missing or not a recording.
  explicit RecordReader(const std::filesystem::path& path);
  ~RecordReader();
  /// The next record, nullopt at the end (or at a torn last record: torn() is then true).
  std::optional<Record> next();
  bool torn() const { return torn_; }

 private:
  std::FILE* file_ = nullptr;
  bool torn_ = false;
};

}  // namespace edgescene::net
