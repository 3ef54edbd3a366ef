#include "io/mcap_writer.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace edgescene::io {
namespace {

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

// Little-endian record building: opcode, uint64 content length (patched by finish()), content.
struct Record {
  std::vector<std::uint8_t> b;
  explicit Record(std::uint8_t op) : b{op, 0, 0, 0, 0, 0, 0, 0, 0} {}
  template <class T>
  void put(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
  }
  void bytes(std::span<const std::uint8_t> d) { b.insert(b.end(), d.begin(), d.end()); }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  std::size_t mark() {  // a uint32 byte length to patch: Map and Array prefixes
    put<std::uint32_t>(0);
    return b.size();
  }
  void patch32(std::size_t after) {
    const auto n = static_cast<std::uint32_t>(b.size() - after);
    for (int i = 0; i < 4; ++i) b[after - 4 + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
  std::vector<std::uint8_t>& finish() {
    const std::uint64_t n = b.size() - 9;
    for (int i = 0; i < 8; ++i) b[1 + i] = static_cast<std::uint8_t>(n >> (8 * i));
    return b;
  }
};

std::uint32_t crc(std::uint32_t c, std::span<const std::uint8_t> d) {
  return static_cast<std::uint32_t>(::crc32(c, d.data(), static_cast<uInt>(d.size())));
}

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& path, const McapWriterOptions& options) : options_(options) {
  if (options_.compression != "zstd" && !options_.compression.empty())
    throw std::invalid_argument("mcap: compression must be zstd or empty, not " + options_.compression);
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("mcap: cannot create " + path.string());
  emit({std::begin(kMagic), std::end(kMagic)});
  Record h(kHeader);
  h.str(options_.profile);
  h.str("edgescene");
  emit(h.finish());
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see errors
  }
  if (file_) std::fclose(file_);
}

void McapWriter::emit(const std::vector<std::uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) throw std::runtime_error("mcap: write failed");
  position_ += bytes.size();
  data_crc_ = crc(data_crc_, bytes);
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     std::span<const std::uint8_t> data) {
  if (schema_records_.size() >= std::numeric_limits<std::uint16_t>::max() - 1)
    throw std::length_error("mcap: too many schemas");
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  Record r(kSchema);
  r.put(id);
  r.str(name);
  r.str(encoding);
  r.put<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  r.bytes(data);
  schema_records_.push_back(r.finish());
  emit(schema_records_.back());
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (schema_id == 0 || schema_id > schema_records_.size()) throw std::invalid_argument("mcap: unknown schema");
  if (channel_records_.size() >= std::numeric_limits<std::uint16_t>::max() - 1)
    throw std::length_error("mcap: too many channels");
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  Record r(kChannel);
  r.put(id);
  r.put(schema_id);
  r.str(topic);
  r.str(message_encoding);
  const std::size_t m = r.mark();
  for (const auto& [k, v] : metadata) r.str(k), r.str(v);
  r.patch32(m);
  channel_records_.push_back(r.finish());
  channel_counts_[id] = 0;
  emit(channel_records_.back());
  return id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                       std::span<const std::uint8_t> data) {
  if (closed_) throw std::logic_error("mcap: write after close");
  if (!channel_counts_.count(channel_id)) throw std::invalid_argument("mcap: unknown channel");
  if (chunk_.empty()) {
    chunk_opened_ = std::chrono::steady_clock::now();
    chunk_start_ = chunk_end_ = log_time;
  }
  Record r(kMessage);
  r.put(channel_id);
  r.put(sequence_[channel_id]++);
  r.put(log_time);
  r.put(publish_time);
  r.bytes(data);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  const auto& rec = r.finish();
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  first_time_ = message_count_ ? std::min(first_time_, log_time) : log_time;
  last_time_ = message_count_ ? std::max(last_time_, log_time) : log_time;
  ++message_count_;
  ++channel_counts_[channel_id];
  const double open_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - chunk_opened_).count();
  if (chunk_.size() >= options_.chunk_bytes || open_s >= options_.chunk_period_s) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  std::vector<std::uint8_t> packed;
  if (options_.compression == "zstd") {
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("mcap: zstd: ") + ZSTD_getErrorName(n));
    packed.resize(n);
  }
  const std::span<const std::uint8_t> payload =
      options_.compression.empty() ? std::span<const std::uint8_t>(chunk_) : packed;
  ChunkIndex ci{chunk_start_, chunk_end_, position_, 0, 0, payload.size(), chunk_.size(), {}};
  Record c(kChunk);
  c.put(chunk_start_);
  c.put(chunk_end_);
  c.put<std::uint64_t>(chunk_.size());
  c.put(crc(0, chunk_));
  c.str(options_.compression);
  c.put<std::uint64_t>(payload.size());
  c.bytes(payload);
  emit(c.finish());
  ci.length = position_ - ci.offset;
  const std::uint64_t indexes_start = position_;
  for (auto& [channel, entries] : chunk_index_) {  // sorted by log time: readers merge them in order
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    ci.index_offsets[channel] = position_;
    Record m(kMessageIndex);
    m.put(channel);
    const std::size_t mk = m.mark();
    for (const auto& [t, off] : entries) m.put(t), m.put(off);
    m.patch32(mk);
    emit(m.finish());
  }
  ci.index_length = position_ - indexes_start;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
  if (std::fflush(file_) != 0) throw std::runtime_error("mcap: flush failed");
}

void McapWriter::close() {
  if (closed_ || !file_) return;
  closed_ = true;
  flush_chunk();
  Record end(kDataEnd);
  end.put(data_crc_);
  emit(end.finish());
  write_summary();
  if (std::fflush(file_) != 0) throw std::runtime_error("mcap: flush failed");
}

void McapWriter::write_summary() {
  const std::uint64_t summary_start = position_;
  data_crc_ = 0;  // from here on: the summary CRC (summary start through the footer's offset field)
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, auto&& write_records) {
    const std::uint64_t start = position_;
    write_records();
    if (position_ > start) groups.push_back({op, start, position_ - start});
  };
  group(kSchema, [&] {
    for (const auto& r : schema_records_) emit(r);
  });
  group(kChannel, [&] {
    for (const auto& r : channel_records_) emit(r);
  });
  group(kChunkIndex, [&] {
    for (const ChunkIndex& ci : chunk_indexes_) {
      Record r(kChunkIndex);
      r.put(ci.start_time);
      r.put(ci.end_time);
      r.put(ci.offset);
      r.put(ci.length);
      const std::size_t mk = r.mark();
      for (const auto& [channel, offset] : ci.index_offsets) r.put(channel), r.put(offset);
      r.patch32(mk);
      r.put(ci.index_length);
      r.str(options_.compression);
      r.put(ci.compressed);
      r.put(ci.uncompressed);
      emit(r.finish());
    }
  });
  group(kStatistics, [&] {
    Record r(kStatistics);
    r.put(message_count_);
    r.put<std::uint16_t>(static_cast<std::uint16_t>(schema_records_.size()));
    r.put<std::uint32_t>(static_cast<std::uint32_t>(channel_records_.size()));
    r.put<std::uint32_t>(0);  // attachments
    r.put<std::uint32_t>(0);  // metadata
    r.put<std::uint32_t>(static_cast<std::uint32_t>(chunk_indexes_.size()));
    r.put(first_time_);
    r.put(last_time_);
    const std::size_t mk = r.mark();
    for (const auto& [channel, n] : channel_counts_) r.put(channel), r.put(n);
    r.patch32(mk);
    emit(r.finish());
  });
  const std::uint64_t offsets_start = position_;
  for (const Group& g : groups) {
    Record r(kSummaryOffset);
    r.put(g.opcode);
    r.put(g.start);
    r.put(g.length);
    emit(r.finish());
  }
  Record f(kFooter);
  f.put(summary_start);
  f.put(offsets_start);
  f.put<std::uint32_t>(0);  // summary_crc, set below
  std::vector<std::uint8_t> footer = f.finish();
  // The summary CRC covers the summary start through the footer's summary_offset_start field.
  const std::uint32_t summary_crc = crc(data_crc_, std::span(footer).first(footer.size() - 4));
  for (int i = 0; i < 4; ++i) footer[footer.size() - 4 + i] = static_cast<std::uint8_t>(summary_crc >> (8 * i));
  emit(footer);
  emit({std::begin(kMagic), std::end(kMagic)});
}

}  // namespace edgescene::io
