#include "io/cdr_writer.hpp"

#include <bit>
#include <limits>
#include <stdexcept>

namespace edgescene::io {

static_assert(std::endian::native == std::endian::little, "CdrWriter copies little-endian host values");

namespace {
constexpr std::size_t kEncapsulation = 4;  // 00 01 00 00: CDR_LE, options 0
std::uint32_t checked_u32(std::size_t n) {
  if (n > std::numeric_limits<std::uint32_t>::max()) throw std::length_error("CDR: sequence longer than 2^32 - 1");
  return static_cast<std::uint32_t>(n);
}
}  // namespace

CdrWriter::CdrWriter() : buffer_{0x00, 0x01, 0x00, 0x00} {}

void CdrWriter::align(std::size_t n) {
  while ((buffer_.size() - kEncapsulation) % n != 0) buffer_.push_back(0);
}

void CdrWriter::string(std::string_view s) {
  u32(checked_u32(s.size() + 1));
  buffer_.insert(buffer_.end(), s.begin(), s.end());
  buffer_.push_back(0);
}

void CdrWriter::sequence_size(std::size_t n) { u32(checked_u32(n)); }

void CdrWriter::byte_sequence(std::span<const std::uint8_t> bytes) {
  sequence_size(bytes.size());
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

}  // namespace edgescene::io
