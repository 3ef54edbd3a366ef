#include "core/semantic_classes.hpp"

namespace edgescene::semantic {

namespace {
constexpr std::array<const char*, kNumClasses> kNames = {
    "background", "wall", "floor",  "ceiling", "window", "door",     "stairs",   "table",
    "chair",      "lamp", "person", "bike",    "box",    "trashbin", "computer", "other"};

// docs/reference/original-system.md §5, colormap RGB.
constexpr std::array<Rgb, kNumClasses> kColors = {{{0, 0, 0},
                                                   {217, 83, 25},
                                                   {158, 158, 158},
                                                   {0, 114, 189},
                                                   {128, 64, 0},
                                                   {255, 255, 64},
                                                   {162, 20, 47},
                                                   {222, 184, 135},
                                                   {126, 47, 142},
                                                   {77, 190, 238},
                                                   {128, 128, 0},
                                                   {196, 64, 128},
                                                   {127, 255, 0},
                                                   {0, 128, 128},
                                                   {255, 0, 255},
                                                   {230, 230, 250}}};

// docs/reference/original-system.md §5: 32 segmentation outputs merged into the 16 output classes.
constexpr std::array<int, 32> kSeg32 = {
    kBackground, kWall,     kFloor,    kCeiling,  kWindow,   kDoor,  kWall,   kStairs,  // 0-7
    kTable,      kChair,    kChair,    kTable,    kTable,    kLamp,  kPerson, kOther,   // 8-15
    kOther,      kBike,     kOther,    kBox,      kOther,    kOther, kOther,  kOther,   // 16-23
    kOther,      kTrashbin, kComputer, kComputer, kComputer, kOther, kOther,  kOther};  // 24-31

// docs/reference/original-system.md §5: detector label → segmentation label.
constexpr std::array<int, 14> kDet13ToSeg32 = {0, 14, 17, 16, 15, 9, 10, 8, 27, 26, 24, 24, 22, 20};
}  // namespace

const char* class_name(int c) { return c >= 0 && c < kNumClasses ? kNames[c] : "unknown"; }

int class_from_name(std::string_view name) {
  for (int c = 0; c < kNumClasses; ++c)
    if (name == kNames[c]) return c;
  return -1;
}

Rgb class_color(int c) { return c >= 0 && c < kNumClasses ? kColors[c] : Rgb{128, 128, 128}; }

int from_segmentation32(int label) { return label >= 0 && label < 32 ? kSeg32[label] : -1; }

int from_detector13(int label) { return label >= 0 && label < 14 ? from_segmentation32(kDet13ToSeg32[label]) : -1; }

int from_coco(int i) {
  if (i < 0 || i >= 80) return -1;
  switch (i) {
    case 0:
      return kPerson;
    case 1:
      return kBike;  // bicycle
    case 3:
      return kBike;  // motorcycle
    case 56:
      return kChair;  // chair
    case 57:
      return kChair;  // couch (a seat)
    case 59:
      return kTable;  // bed: large horizontal furniture, like the authors' table merge
    case 60:
      return kTable;  // dining table
    case 62:
      return kComputer;  // tv
    case 63:
      return kComputer;  // laptop
    case 64:
    case 66:
      return kComputer;  // mouse, keyboard
    case 24:
    case 26:
    case 28:
      return kBox;  // backpack, handbag, suitcase
    default:
      return kOther;
  }
}

}  // namespace edgescene::semantic
