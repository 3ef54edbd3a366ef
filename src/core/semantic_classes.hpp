#pragma once
// The 16-class semantic taxonomy of the map (paper §3.3; docs/reference/original-system.md §5): names, display colours
// and the maps from detector / segmentation label spaces into it.
//
// The class count C is configurable where probabilities are stored (SemanticCloud::num_classes, the
// map's Options); this file defines the default taxonomy with C = 16.
#include <array>
#include <cstdint>
#include <string_view>

namespace edgescene::semantic {

/// Class indices of the 16-class taxonomy (the authors' merged colormap, docs/reference/original-system.md §5).
enum ClassId : int {
  kBackground = 0,
  kWall,  ///< + column
  kFloor,
  kCeiling,
  kWindow,
  kDoor,
  kStairs,
  kTable,  ///< + cabinet, shelf
  kChair,  ///< + seat, couch
  kLamp,
  kPerson,  ///< never stored in the map (people are tracked as skeletons)
  kBike,
  kBox,
  kTrashbin,
  kComputer,  ///< + TV, screen, laptop
  kOther,     ///< animal, vehicle, poster, book, toy, appliances, glass, bottle, food
};
inline constexpr int kNumClasses = 16;

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// Lower-case name ("chair"); "unknown" for an index outside the taxonomy.
const char* class_name(int c);
/// Class of a name (as class_name() writes it); −1 when unknown.
int class_from_name(std::string_view name);
/// Display colour (docs/reference/original-system.md §5 colormap); grey (128,128,128) outside the taxonomy.
Rgb class_color(int c);

/// COCO detector label (the 80 contiguous indices 0..79 of COCO-trained detectors, 0 = person) → class.
/// Everything indoor-irrelevant maps to kOther; −1 for an index outside 0..79.
int from_coco(int coco_index);
/// The authors' 13-class detector (1 person, 2 cycle, 3 vehicle, 4 animal, 5 chair, 6 couch, 7 table,
/// 8 tv, 9 laptop, 10 microwave, 11 oven, 12 fridge, 13 book; 0 = NONE → kBackground) → class.
int from_detector13(int label);
/// The authors' 32-class ADE20K-indoor segmentation output (docs/reference/original-system.md §5) → class (−1 outside).
int from_segmentation32(int label);

}  // namespace edgescene::semantic
