#pragma once
// The waiting schedule of a dropped stream and the accounting of the gaps it leaves: pure logic (no
// clock of its own), so that it is tested without a stream.
#include "io/frame_source.hpp"

namespace edgescene::io {

class ReconnectBackoff {
 public:
  explicit ReconnectBackoff(const LiveCaptureOptions& o) : initial_(o.backoff_initial_s), max_(o.backoff_max_s) {}
  /// The wait before the next attempt (s): initial, doubling, capped at the maximum.
  double next_wait() {
    const double w = wait_ > 0 ? wait_ : initial_;
    wait_ = std::min(w * 2, max_);
    return std::min(w, max_);
  }
  void reset() { wait_ = 0; }

 private:
  double initial_, max_, wait_ = 0;
};

/// Adds one reconnect with the given gap (s) to the counters.
inline void count_gap(SourceStats& s, double gap_s) {
  ++s.reconnects;
  s.gap_total_s += gap_s;
  s.gap_max_s = std::max(s.gap_max_s, gap_s);
}

}  // namespace edgescene::io
