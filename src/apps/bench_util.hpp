#pragma once
// Small helpers the `bench …` commands share: wall-clock milliseconds, the median, the CPU's name.
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "bench/timing.hpp"
#include "core/order_statistics.hpp"

namespace edgescene::apps {

using bench::clock_type;
using bench::ms_since;

/// "model name" of /proc/cpuinfo, for the benchmark reports.
inline std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

}  // namespace edgescene::apps
