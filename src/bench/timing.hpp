#pragma once
// Wall-clock milliseconds and progress reports, shared by the benchmarks (bench/) and the `bench …` commands.
#include <chrono>
#include <functional>
#include <string>

namespace edgescene::bench {

using clock_type = std::chrono::steady_clock;

inline double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

/// Progress of a long benchmark ("label", done, total); the CLI prints it on stderr. Empty: silent.
using Progress = std::function<void(const std::string& label, long done, long total)>;

inline void report(const Progress& progress, const std::string& label, long done, long total) {
  if (progress) progress(label, done, total);
}

}  // namespace edgescene::bench
