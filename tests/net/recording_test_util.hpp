#pragma once
// The records of an intact version 2 recording (net/recorder.hpp's layout, read independently of
// RecordReader): where each starts, how long it is, its topic. For tests that damage chosen records.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace edgescene::recording_test {

struct RecordSpan {
  std::size_t offset = 0, size = 0;  ///< from the file's first byte; header included
  std::string topic;
};

inline std::vector<RecordSpan> record_spans(const std::vector<std::uint8_t>& file) {
  std::vector<RecordSpan> out;
  std::size_t pos = 8;  // magic
  while (pos + 12 <= file.size()) {
    std::uint32_t body = 0, tl = 0;
    std::memcpy(&body, file.data() + pos + 4, 4);
    std::memcpy(&tl, file.data() + pos + 12 + 8, 4);
    out.push_back({pos, 12 + body, std::string(reinterpret_cast<const char*>(file.data() + pos + 24), tl)});
    pos += 12 + body;
  }
  return out;
}

}  // namespace edgescene::recording_test
