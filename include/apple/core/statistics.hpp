#pragma once
// Summary statistics of measured samples (tick times, errors, trial durations), one definition for
// every report.

#include <span>

namespace apple {

/// The p-quantile (p in [0, 1]) of `values` by linear interpolation between the order statistics
/// (p = 0.5 the median, p = 1 the maximum); 0 for no values. Throws std::invalid_argument for p
/// outside [0, 1]. Allocates a sorted copy.
[[nodiscard]] double percentile(std::span<const double> values, double p);

/// The nearest-rank q-quantile (q in [0, 1]) of `values` without a copy: the order statistic of
/// index floor(q * (n - 1)) (q = 0.5 the lower median, q = 1 the maximum), found by
/// std::nth_element, so `values` is reordered and nothing is allocated; for the hot loops (the
/// detectors' per-frame quantiles). 0 for no values. Throws std::invalid_argument for q outside
/// [0, 1].
[[nodiscard]] double quantile_in_place(std::span<double> values, double q);

}  // namespace apple
