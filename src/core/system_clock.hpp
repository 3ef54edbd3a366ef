#pragma once
// The clock sensors stamp frames with: the system (wall) clock, NTP-synchronised across machines in a
// deployment, as nanoseconds since the epoch.
#include "core/stamp.hpp"

namespace edgescene {

/// The system clock now, epoch ns.
Stamp system_clock_ns();

}  // namespace edgescene
