#pragma once
// An MCAP file writer (the MCAP format specification, version 0): magic, Header, Schema and Channel
// records in the data section, Message records in zstd-compressed Chunks each followed by its Message
// Index records, then Data End, the summary section (Schemas, Channels, Chunk Indexes, Statistics), the
// Summary Offsets, Footer and closing magic, with CRC-32s, so readers can seek by time and channel.
// A chunk is written (and the file flushed) once it holds chunk_bytes or has been open chunk_period_s:
// a process killed mid-run leaves every complete chunk readable by a streaming reader.
// Not thread-safe: one thread writes.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace edgescene::io {

struct McapWriterOptions {
  /// Uncompressed bytes after which a chunk is written. 1 MiB: one map output of a furnished hall
  /// (≈ 40 k voxels × 24 B) fits in one chunk.
  std::size_t chunk_bytes = 1 << 20;
  /// Seconds (steady clock) a chunk stays open at most, checked at each message: what a kill -9 can lose.
  double chunk_period_s = 1.0;
  /// "zstd" or "" (none).
  std::string compression = "zstd";
  /// zstd level 3: zstd's own default (ratio vs speed).
  int zstd_level = 3;
  std::string profile = "ros2";  ///< the Header's profile: ros2msg schemas, cdr messages
};

class McapWriter {
 public:
  /// Writes the magic and Header. Throws std::runtime_error when the file cannot be created.
  McapWriter(const std::filesystem::path& path, const McapWriterOptions& options = {});
  ~McapWriter();  ///< close(); errors then are swallowed
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (ids from 1); written to the data section at once.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, std::span<const std::uint8_t> data);
  /// A channel (ids from 1) on a schema from add_schema; written to the data section at once.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// One message; log_time and publish_time in ns. Throws std::invalid_argument for an unknown channel.
  void write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
             std::span<const std::uint8_t> data);
  /// Writes the open chunk, the summary and the footer; the file is complete. Idempotent.
  void close();

  std::uint64_t messages() const { return message_count_; }
  std::uint32_t chunks() const { return static_cast<std::uint32_t>(chunk_indexes_.size()); }
  std::uint64_t bytes_written() const { return position_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length, index_length, compressed, uncompressed;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void flush_chunk();
  void emit(const std::vector<std::uint8_t>& bytes);
  void write_summary();

  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;  ///< CRC of everything written so far (the data section, until Data End)
  std::vector<std::vector<std::uint8_t>> schema_records_, channel_records_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::vector<std::uint8_t> chunk_;  ///< the open chunk's uncompressed records
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  ///< (log time, offset)
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  bool closed_ = false;
};

}  // namespace edgescene::io
