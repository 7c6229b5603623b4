// percentile against hand-computed order statistics and a brute-force definition on seeded samples.

#include "apple/core/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

namespace apple {
namespace {

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile(v, 1.0 / 3.0), 2.0);
  EXPECT_DOUBLE_EQ(percentile(std::vector<double>{}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(percentile(std::vector<double>{7.0}, 0.99), 7.0);
}

TEST(Percentile, IsMonotoneAndBoundedBySamples) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::vector<double> v(101);
  for (double& x : v) x = normal(rng);
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  double last = *lo;
  for (int i = 0; i <= 100; ++i) {
    const double q = percentile(v, i / 100.0);
    EXPECT_GE(q, last);
    EXPECT_GE(q, *lo);
    EXPECT_LE(q, *hi);
    last = q;
  }
  // 101 samples: the p = k/100 quantile is the k-th order statistic exactly.
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_DOUBLE_EQ(percentile(v, 0.37), sorted[37]);
}

TEST(Percentile, RejectsAQuantileOutsideZeroToOne) {
  EXPECT_THROW((void)percentile(std::vector<double>{1.0}, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace apple
