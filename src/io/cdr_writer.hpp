#pragma once
// ROS 2's wire encoding: OMG CDR (XCDR1), little endian, as rmw's Fast CDR writes it. The buffer opens
// with the 4-byte encapsulation header 00 01 00 00 (CDR_LE); every primitive is aligned to its own size
// (8-byte types to 8), counted from the byte after that header. Strings are a uint32 length including
// the terminating NUL, the bytes, the NUL; sequences a uint32 element count, then the elements;
// fixed-size arrays only their elements.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace edgescene::io {

class CdrWriter {
 public:
  CdrWriter();
  void boolean(bool v) { u8(v ? 1 : 0); }
  void u8(std::uint8_t v) { buffer_.push_back(v); }
  void i32(std::int32_t v) { put(v); }
  void u32(std::uint32_t v) { put(v); }
  void u64(std::uint64_t v) { put(v); }
  void f32(float v) { put(v); }
  void f64(double v) { put(v); }
  void string(std::string_view s);
  /// The element count that opens a sequence.
  void sequence_size(std::size_t n);
  /// A uint8[] sequence: count and bytes.
  void byte_sequence(std::span<const std::uint8_t> bytes);
  /// Bytes written so far, the encapsulation header included.
  std::size_t size() const { return buffer_.size(); }
  const std::vector<std::uint8_t>& data() const { return buffer_; }
  std::vector<std::uint8_t> take() { return std::move(buffer_); }

 private:
  void align(std::size_t n);
  template <class T>
  void put(T v) {
    align(sizeof(T));
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);  // the host is little endian (static_assert in .cpp)
    buffer_.insert(buffer_.end(), p, p + sizeof(T));
  }
  std::vector<std::uint8_t> buffer_;
};

}  // namespace edgescene::io
