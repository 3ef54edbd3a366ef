#pragma once
// Medians and percentiles of measured samples (timings, errors), one definition for every report.
#include <vector>

namespace edgescene {

/// Upper median: the element at size/2 after sorting; 0 for no samples.
double median(std::vector<double> v);

/// Nearest-rank percentile, q in [0, 1]; NaN for no samples.
double percentile(std::vector<double> v, double q);

}  // namespace edgescene
