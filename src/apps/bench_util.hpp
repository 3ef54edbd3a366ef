#pragma once
// Small helpers the `bench …` commands share: wall-clock milliseconds, the median, the CPU's name.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

namespace edgescene::apps {

using clock_type = std::chrono::steady_clock;

inline double ms_since(clock_type::time_point t0) {
  return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
}

/// Upper median (0 for none).
inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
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
