#pragma once
// Small helpers the `bench …` commands share: wall-clock milliseconds, the median, the CPU's name.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "core/order_statistics.hpp"

namespace edgescene::apps {

using clock_type = std::chrono::steady_clock;

inline double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}


/// "model name" of /proc/cpuinfo, for the benchmark reports.
inline std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

}  // namespace edgescene::apps
