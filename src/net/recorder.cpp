#include "net/recorder.hpp"

#include <cstring>
#include <stdexcept>

namespace edgescene::net {

namespace {
constexpr char kMagic[8] = {'E', 'S', 'R', 'E', 'C', '0', '0', '1'};
constexpr std::uint32_t kMaxField = 256u << 20;  // a larger length is a corrupt file, not a message
}  // namespace

Recorder::Recorder(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "wb")) {
  if (!file_) throw std::runtime_error("cannot create recording " + path.string());
  std::fwrite(kMagic, 1, sizeof kMagic, file_);
}

Recorder::~Recorder() {
  if (file_) std::fclose(file_);
}

void Recorder::write(Stamp t, const Received& m) {
  const auto tl = static_cast<std::uint32_t>(m.topic.size());
  const auto pl = static_cast<std::uint32_t>(m.payload.size());
  std::fwrite(&t, sizeof t, 1, file_);
  std::fwrite(&tl, sizeof tl, 1, file_);
  std::fwrite(m.topic.data(), 1, tl, file_);
  std::fwrite(&pl, sizeof pl, 1, file_);
  std::fwrite(m.payload.data(), 1, pl, file_);
  ++records_;
}

void Recorder::flush() { std::fflush(file_); }

RecordReader::RecordReader(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "rb")) {
  if (!file_) throw std::runtime_error("cannot open recording " + path.string());
  char magic[sizeof kMagic];
  if (std::fread(magic, 1, sizeof magic, file_) != sizeof magic || std::memcmp(magic, kMagic, sizeof magic) != 0) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path.string() + " is not an edgescene recording");
  }
}

RecordReader::~RecordReader() {
  if (file_) std::fclose(file_);
}

std::optional<Record> RecordReader::next() {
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
