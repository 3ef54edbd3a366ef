#include "bench/map_difference.hpp"

namespace edgescene::bench {

MapDifference compare_maps(const map::VoxelMap& a, const map::VoxelMap& b) {
  MapDifference d;
  for (map::VoxelMap::Slot s = 0; s < a.size(); ++s) {
    const map::VoxelMap::Slot t = b.find_key(a.key(s));
    if (t == map::VoxelMap::kNoSlot)
      ++d.only_a;
    else
      d.argmax_differs += a.best_class(s).cls != b.best_class(t).cls;
  }
  for (map::VoxelMap::Slot s = 0; s < b.size(); ++s) d.only_b += a.find_key(b.key(s)) == map::VoxelMap::kNoSlot;
  return d;
}

}  // namespace edgescene::bench
