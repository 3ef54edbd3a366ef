#pragma once
// Frames a sensor queued while the backend was down (ZeroMQ keeps up to SocketOptions::hwm messages per
// peer) arrive in a burst when a backend (re)starts: fusing them costs CPU on a past the sensors have
// left, and their feedback is useless (a sensor ignores feedback older than its validity window,
// FeedbackFusionOptions::max_delay = 1 s). A frame stamped more than the stale limit before the
// backend's clock at start-up was sent before the backend existed: it is dropped and counted.
// Self-limiting: once a sensor's clock passes (start − limit) nothing of it is dropped any more, so a
// sensor whose clock is behind by d loses at most its first d − limit seconds (stamps: core/stamp.hpp).
#include "core/stamp.hpp"

namespace edgescene::net {

/// The default stale limit, s: the sensors' feedback validity window.
inline constexpr double kStaleAtStartLimitS = 1.0;

/// True when a frame stamped `stamp` predates the backend's start (`start_clock_ns`, the sensors'
/// clock: system time) by more than limit_s. limit_s ≤ 0: never.
constexpr bool stale_at_start(Stamp stamp, Stamp start_clock_ns, double limit_s) {
  return limit_s > 0 && stamp < start_clock_ns - from_seconds(limit_s);
}

}  // namespace edgescene::net
