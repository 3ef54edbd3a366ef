#include "core/system_clock.hpp"

#include <chrono>

namespace edgescene {

Stamp system_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace edgescene
