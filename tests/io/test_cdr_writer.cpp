// CDR (XCDR1 little endian) layout: the encapsulation header, alignment counted after it, strings
// with their NUL, sequences with their count.
#include <gtest/gtest.h>

#include "io/cdr_writer.hpp"

namespace edgescene::io {
namespace {

TEST(CdrWriter, OpensWithTheLittleEndianEncapsulationHeader) {
  CdrWriter w;
  EXPECT_EQ(w.data(), (std::vector<std::uint8_t>{0x00, 0x01, 0x00, 0x00}));
}

TEST(CdrWriter, AlignsEachPrimitiveToItsSizeAfterTheHeader) {
  CdrWriter w;
  w.u8(7);     // offset 0
  w.u32(1);    // padded to offset 4
  w.u8(9);     // offset 8
  w.f64(1.0);  // padded to offset 16 (XCDR1: 8-byte types align to 8)
  const auto& d = w.data();
  ASSERT_EQ(d.size(), 4u + 24u);
  EXPECT_EQ(d[4], 7);
  EXPECT_EQ(d[5] | d[6] | d[7], 0) << "padding is zero";
  EXPECT_EQ(d[8], 1);
  EXPECT_EQ(d[12], 9);
  EXPECT_EQ(d[4 + 16 + 7], 0x3f);  // 1.0 = 0x3ff0000000000000, little endian: top byte last
  EXPECT_EQ(d[4 + 16 + 6], 0xf0);
}

TEST(CdrWriter, StringsCountTheirNulAndSequencesTheirElements) {
  CdrWriter w;
  w.string("map");
  w.sequence_size(2);
  const std::uint8_t bytes[] = {5, 6};
  w.byte_sequence(bytes);
  const std::vector<std::uint8_t> want{0, 1, 0, 0, 4, 0, 0, 0, 'm', 'a', 'p', 0, 2, 0, 0, 0, 2, 0, 0, 0, 5, 6};
  EXPECT_EQ(w.data(), want);
}

}  // namespace
}  // namespace edgescene::io
