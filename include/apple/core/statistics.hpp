#pragma once
// Summary statistics of measured samples (tick times, errors, trial durations), one definition for
// every report.

#include <span>

namespace apple {

/// The p-quantile (p in [0, 1]) of `values` by linear interpolation between the order statistics
/// (p = 0.5 the median, p = 1 the maximum); 0 for no values. Throws std::invalid_argument for p
/// outside [0, 1]. Allocates a sorted copy.
[[nodiscard]] double percentile(std::span<const double> values, double p);

}  // namespace apple
