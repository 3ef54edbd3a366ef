#pragma once
// Bounds on the stamps that come off the wire. Fusion waits for the newest view of a frame set, so one
// stamp far in the future would make every honest view "late" until the clock caught up with it; one far
// in the past would poison a sensor's offset. Each stream (topic) is checked against the backend's clock
// (absolute bound) and against its own running clock offset (a stream's stamps do not jump ahead of it).
// Pure: the caller passes its clock (system clock ns: sensors stamp on the NTP-synchronised wall clock).
#include <map>
#include <string>

#include "core/stamp.hpp"

namespace edgescene::net {

struct StampGateOptions {
  bool enabled = true;  ///< off for a replay of a recording (stamps from another day, handled at full speed)
  /// s a stamp may be ahead of the backend's clock. Sensors stamp at capture, so an honest stamp is
  /// behind it by the capture-to-arrival latency (tens of ms); 2 s covers NTP offsets with a wide margin.
  double max_lead_s = 2.0;
  /// s a stamp may be behind the backend's clock: a backlog, or a recording republished with
  /// `replay --to` a few minutes after it was made.
  double max_lag_s = 300.0;
  /// s a stream's stamp may be ahead of its running offset estimate (the decaying maximum of stamp − clock
  /// over its accepted messages, i.e. its least-delayed message). Honest streams move in 33 ms steps.
  double max_jump_ahead_s = 0.5;
  /// s per s of clock the estimate decays by, so that a sensor whose clock is slewed back is followed.
  double offset_decay = 0.1;
  /// This many consecutive messages of a stream rejected as jumped ahead, agreeing within max_jump_ahead_s,
  /// re-anchor its estimate (a sensor whose clock stepped, or a first message stamped far in the past by
  /// someone else): 10 ≈ 0.33 s of a 30 Hz stream.
  int reanchor_after = 10;
};

enum class StampVerdict { kAccepted, kTooFarAhead, kTooFarBehind, kJumpedAhead };

class StampGate {
 public:
  explicit StampGate(StampGateOptions options = {}) : o_(options) {}
  /// Checks one message of `stream` (its topic) stamped `stamp`, arriving at `now` (backend clock, ns).
  /// Only accepted stamps move the stream's offset estimate. own_clock false: the absolute bounds only
  /// (clouds: 1 Hz streams whose stamps decide no frame set; a recording republished at full speed moves
  /// their stamps by a second per message).
  StampVerdict check(const std::string& stream, Stamp stamp, Stamp now, bool own_clock = true);
  /// The stream's current offset estimate (s; stamp − clock), or 0 when never seen.
  double offset_s(const std::string& stream) const;
  std::size_t streams() const { return streams_.size(); }

 private:
  struct Stream {
    double offset_s = 0;                  // decaying max of stamp − now
    Stamp updated = 0;                    // now at the last accepted message
    int rejected_run = 0;                 // consecutive messages rejected as jumped ahead
    double run_min_s = 0, run_max_s = 0;  // their offsets
  };
  StampGateOptions o_;
  std::map<std::string, Stream> streams_;
};

}  // namespace edgescene::net
