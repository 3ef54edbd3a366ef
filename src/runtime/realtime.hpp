#pragma once
// Real-time scheduling for the latency-critical processes (backend, sensors, the loop benchmark).
//
// Why: the loop's tail on a busy machine is the time-sharing scheduler's wake-up latency, not the
// work. With the backend, the sensors' thread and ZeroMQ's I/O threads on 2 cores, a woken I/O thread
// waits up to a few ms for its turn; under SCHED_FIFO it runs at once (docs/network.md, "Real-time
// scheduling": bench latency --sensors 20, p99 6.9 → 3.9 ms).
#include <string>

namespace edgescene::runtime {

/// SCHED_FIFO at `priority` (1..99) for the calling thread. Threads it creates afterwards inherit the
/// policy (ZeroMQ's I/O threads too, if their context is made later), so call it first. Needs root,
/// CAP_SYS_NICE or an RLIMIT_RTPRIO ≥ priority. Returns false and says why otherwise.
bool set_realtime_scheduling(int priority, std::string* error);

/// A command's `--realtime P`: nothing for 0, else set_realtime_scheduling or a runtime_error
/// "<command>: --realtime: <why>".
void apply_realtime_option(int priority, const std::string& command);

/// The help text of `--realtime` (backend, sensor, bench latency).
inline constexpr const char* kRealtimeHelp =
    "SCHED_FIFO at this priority (1-99) for the process's threads, ZeroMQ's included (docs/network.md "
    "\"Real-time scheduling\"; needs root or CAP_SYS_NICE; 0: off)";

}  // namespace edgescene::runtime
