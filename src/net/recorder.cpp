#include "net/recorder.hpp"

#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace edgescene::net {

namespace {

// CRC-32 (IEEE 802.3, zlib's), continuing from `crc` (0 to start).
std::uint32_t crc32_of(std::span<const std::uint8_t> data, std::uint32_t crc = 0) {
  return static_cast<std::uint32_t>(crc32_z(crc, data.data(), data.size()));
}

constexpr char kMagicV1[8] = {'E', 'S', 'R', 'E', 'C', '0', '0', '1'};
constexpr char kMagicV2[8] = {'E', 'S', 'R', 'E', 'C', '0', '0', '2'};
constexpr std::uint32_t kSync = 0x3252E5E5;      // bytes E5 E5 'R' '2': rare in FlatBuffers payloads
constexpr std::uint32_t kMaxField = 256u << 20;  // a larger length is a corrupt file, not a message
constexpr std::size_t kHeader = 12;              // sync, body bytes, CRC

template <typename T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <typename T>
void put(std::vector<std::uint8_t>& out, const T& v) {
  const std::size_t n = out.size();
  out.resize(n + sizeof v);
  std::memcpy(out.data() + n, &v, sizeof v);
}
}  // namespace

Recorder::Recorder(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "wb")) {
  if (!file_) throw std::runtime_error("cannot create recording " + path.string() + ": " + std::strerror(errno));
  std::fwrite(kMagicV2, 1, sizeof kMagicV2, file_);
}

Recorder::~Recorder() {
  if (file_) std::fclose(file_);
}

void Recorder::write(Stamp t, const Received& m) {
  std::vector<std::uint8_t> rec;
  rec.reserve(kHeader + 16 + m.topic.size() + m.payload.size());
  const auto body = static_cast<std::uint32_t>(16 + m.topic.size() + m.payload.size());
  put(rec, kSync);
  put(rec, body);
  put(rec, std::uint32_t{0});  // CRC, below
  put(rec, t);
  put(rec, static_cast<std::uint32_t>(m.topic.size()));
  rec.insert(rec.end(), m.topic.begin(), m.topic.end());
  put(rec, static_cast<std::uint32_t>(m.payload.size()));
  rec.insert(rec.end(), m.payload.begin(), m.payload.end());
  // The CRC covers the length too: a flipped length is caught like a flipped payload byte.
  const std::uint32_t crc = crc32_of(std::span<const std::uint8_t>(rec).subspan(4, 4));
  const std::uint32_t full = crc32_of(std::span<const std::uint8_t>(rec).subspan(kHeader), crc);
  std::memcpy(rec.data() + 8, &full, 4);
  std::fwrite(rec.data(), 1, rec.size(), file_);
  ++records_;
}

void Recorder::flush() { std::fflush(file_); }

RecordReader::RecordReader(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "rb")) {
  if (!file_) throw std::runtime_error("cannot open recording " + path.string() + ": " + std::strerror(errno));
  char magic[8];
  const bool read = std::fread(magic, 1, sizeof magic, file_) == sizeof magic;
  if (read && std::memcmp(magic, kMagicV1, sizeof magic) == 0)
    version_ = 1;
  else if (!read || std::memcmp(magic, kMagicV2, sizeof magic) != 0) {
    std::fclose(file_);
    file_ = nullptr;
    const bool newer = read && std::memcmp(magic, kMagicV2, 5) == 0;
    throw std::runtime_error(path.string() + (newer ? " is a recording of a newer format (" +
                                                          std::string(magic + 5, 3) + "); this build reads 001 and 002"
                                                    : std::string(" is not an edgescene recording")));
  }
  std::fseek(file_, 0, SEEK_END);
  size_ = std::ftell(file_);
  std::fseek(file_, sizeof magic, SEEK_SET);
}

RecordReader::~RecordReader() {
  if (file_) std::fclose(file_);
}

std::optional<Record> RecordReader::read_framed(long at) {
  std::uint8_t h[kHeader];
  if (at + static_cast<long>(kHeader) > size_) return std::nullopt;
  std::fseek(file_, at, SEEK_SET);
  if (std::fread(h, 1, kHeader, file_) != kHeader || get<std::uint32_t>(h) != kSync) return std::nullopt;
  const auto body = get<std::uint32_t>(h + 4);
  if (body < 16 || body > kMaxField || at + static_cast<long>(kHeader + body) > size_) return std::nullopt;
  std::vector<std::uint8_t> b(body);
  if (std::fread(b.data(), 1, body, file_) != body) return std::nullopt;
  const std::uint32_t crc = crc32_of(b, crc32_of(std::span<const std::uint8_t>(h + 4, 4)));
  if (crc != get<std::uint32_t>(h + 8)) return std::nullopt;
  const auto tl = get<std::uint32_t>(b.data() + 8);
  if (tl > body - 16) return std::nullopt;
  const auto pl = get<std::uint32_t>(b.data() + 12 + tl);
  if (16 + std::size_t{tl} + pl != body) return std::nullopt;
  Record r;
  r.t = get<Stamp>(b.data());
  r.message.topic.assign(reinterpret_cast<const char*>(b.data() + 12), tl);
  r.message.payload.assign(b.begin() + 16 + tl, b.end());
  return r;
}

long RecordReader::records_between(long from, long to) {
  // Follows the damaged records' own headers while each one's length lands on the next sync word (or
  // on `to`): two payload-damaged records in a row are two. Where the framing breaks (a damaged sync
  // word or length), the rest of the stretch counts as one record.
  const auto sync_at = [this](long at, std::uint8_t* h, std::size_t n) {
    std::fseek(file_, at, SEEK_SET);
    return std::fread(h, 1, n, file_) == n && get<std::uint32_t>(h) == kSync;
  };
  std::uint8_t h[kHeader];
  long count = 0, at = from;
  while (at < to && sync_at(at, h, kHeader)) {
    const long end = at + static_cast<long>(kHeader + get<std::uint32_t>(h + 4));
    if (end > to || end <= at || (end < to && !sync_at(end, h, 4))) break;
    ++count;
    at = end;
  }
  return count + (at < to ? 1 : 0);
}

std::optional<Record> RecordReader::next() {
  if (version_ == 1) return next_v1();
  const long start = std::ftell(file_);
  if (start >= size_) return std::nullopt;  // clean end
  if (auto r = read_framed(start)) return r;
  // Damaged: try each later occurrence of the sync word until a record checks out (a sync word inside
  // the damaged record's payload fails its CRC like any other bad candidate).
  std::vector<std::uint8_t> buf(1 << 16);
  for (long at = start + 1; at + static_cast<long>(kHeader) <= size_;) {
    std::fseek(file_, at, SEEK_SET);
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), file_);
    if (n < 4) break;
    for (std::size_t i = 0; i + 4 <= n; ++i) {
      if (get<std::uint32_t>(buf.data() + i) != kSync) continue;
      if (auto r = read_framed(at + static_cast<long>(i))) {
        const long after = std::ftell(file_);  // the next record starts here
        damaged_ += records_between(start, at + static_cast<long>(i));
        std::fseek(file_, after, SEEK_SET);
        skipped_bytes_ += at + static_cast<long>(i) - start;
        return r;
      }
    }
    at += static_cast<long>(n) - 3;  // a sync word across the chunk boundary is seen in the next chunk
  }
  torn_ = true;  // nothing intact after `start`: a partial or damaged last record
  skipped_bytes_ += size_ - start;
  std::fseek(file_, 0, SEEK_END);
  return std::nullopt;
}

std::optional<Record> RecordReader::next_v1() {
  Record r;
  std::uint32_t tl = 0, pl = 0;
  if (std::fread(&r.t, sizeof r.t, 1, file_) != 1) return std::nullopt;  // clean end
  auto torn = [&] {
    torn_ = true;
    return std::nullopt;
  };
  if (std::fread(&tl, sizeof tl, 1, file_) != 1 || tl > kMaxField) return torn();
  r.message.topic.resize(tl);
  if (std::fread(r.message.topic.data(), 1, tl, file_) != tl) return torn();
  if (std::fread(&pl, sizeof pl, 1, file_) != 1 || pl > kMaxField) return torn();
  r.message.payload.resize(pl);
  if (std::fread(r.message.payload.data(), 1, pl, file_) != pl) return torn();
  return r;
}

}  // namespace edgescene::net
