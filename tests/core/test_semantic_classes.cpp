#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/semantic_classes.hpp"
#include "core/semantic_cloud.hpp"

namespace edgescene {
namespace {

using namespace semantic;

TEST(SemanticClasses, NamesRoundTripAndColoursMatchOriginal) {
  std::set<std::string> names;
  for (int c = 0; c < kNumClasses; ++c) {
    names.insert(class_name(c));
    EXPECT_EQ(class_from_name(class_name(c)), c);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kNumClasses));
  EXPECT_EQ(class_from_name("no-such-class"), -1);
  EXPECT_STREQ(class_name(kPerson), "person");
  EXPECT_EQ(kPerson, 10);
  // docs/reference/original-system.md §5 colormap spot checks.
  EXPECT_EQ(class_color(kWall), (Rgb{217, 83, 25}));
  EXPECT_EQ(class_color(kFloor), (Rgb{158, 158, 158}));
  EXPECT_EQ(class_color(kChair), (Rgb{126, 47, 142}));
  EXPECT_EQ(class_color(kOther), (Rgb{230, 230, 250}));
}

TEST(SemanticClasses, DetectorAndSegmentationMaps) {
  EXPECT_EQ(from_coco(0), kPerson);
  EXPECT_EQ(from_coco(56), kChair);
  EXPECT_EQ(from_coco(60), kTable);
  EXPECT_EQ(from_coco(63), kComputer);
  EXPECT_EQ(from_coco(80), -1);
  EXPECT_EQ(from_coco(-1), -1);
  for (int i = 0; i < 80; ++i) {
    EXPECT_GE(from_coco(i), 0);
    EXPECT_LT(from_coco(i), kNumClasses);
  }
  // docs/reference/original-system.md §5: detector → segmentation [0,14,17,16,15,9,10,8,27,26,24,24,22,20], then
  // merged.
  EXPECT_EQ(from_detector13(0), kBackground);
  EXPECT_EQ(from_detector13(1), kPerson);
  EXPECT_EQ(from_detector13(2), kBike);
  EXPECT_EQ(from_detector13(5), kChair);
  EXPECT_EQ(from_detector13(6), kChair);  // couch → seat → chair
  EXPECT_EQ(from_detector13(7), kTable);
  EXPECT_EQ(from_detector13(8), kComputer);    // tv
  EXPECT_EQ(from_detector13(13), kOther);      // book
  EXPECT_EQ(from_segmentation32(6), kWall);    // column
  EXPECT_EQ(from_segmentation32(12), kTable);  // shelf
  EXPECT_EQ(from_segmentation32(25), kTrashbin);
  EXPECT_EQ(from_segmentation32(32), -1);
}

TEST(SemanticCloud, RowsAndLabels) {
  SemanticCloud c;
  c.push_back_label({1, 2, 3}, kChair, 0.7f);
  const float row[16] = {0, 0, 1};
  c.push_back({4, 5, 6}, row);
  ASSERT_TRUE(c.consistent());
  EXPECT_EQ(c.size(), 2u);
  float sum = 0;
  for (float p : c.class_probs(0)) sum += p;
  EXPECT_NEAR(sum, 1.f, 1e-6f);
  EXPECT_FLOAT_EQ(c.class_probs(0)[kChair], 0.7f);
  EXPECT_FLOAT_EQ(c.class_probs(1)[kFloor], 1.f);
  c.probs.pop_back();
  EXPECT_FALSE(c.consistent());
}

}  // namespace
}  // namespace edgescene
