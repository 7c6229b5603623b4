// percentile and quantile_in_place against hand-computed order statistics and a sorted copy of
// seeded samples.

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

TEST(QuantileInPlace, IsTheNearestRankOrderStatisticOfASortedCopy) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (const std::size_t n : {1u, 2u, 5u, 100u, 1001u}) {
    std::vector<double> v(n);
    for (double& x : v) x = normal(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (const double q : {0.0, 0.1, 0.25, 0.5, 0.9, 0.98, 0.99, 1.0}) {
      SCOPED_TRACE(::testing::Message() << "n " << n << ", q " << q << ", seed 11");
      std::vector<double> work = v;
      const double got = quantile_in_place(work, q);
      EXPECT_EQ(got, sorted[static_cast<std::size_t>(q * static_cast<double>(n - 1))]);
      // Reordered, not changed: the same multiset.
      std::sort(work.begin(), work.end());
      EXPECT_EQ(work, sorted);
    }
  }
}

TEST(QuantileInPlace, HandComputedValuesAndBounds) {
  std::vector<double> v = {4.0, 1.0, 3.0, 2.0};
  EXPECT_EQ(quantile_in_place(v, 0.0), 1.0);
  EXPECT_EQ(quantile_in_place(v, 0.5), 2.0);  // index floor(0.5 * 3) = 1: the lower median
  EXPECT_EQ(quantile_in_place(v, 0.9), 3.0);  // index floor(2.7) = 2
  EXPECT_EQ(quantile_in_place(v, 1.0), 4.0);
  std::vector<double> empty;
  EXPECT_EQ(quantile_in_place(empty, 0.5), 0.0);
  EXPECT_THROW((void)quantile_in_place(v, -0.1), std::invalid_argument);
  EXPECT_THROW((void)quantile_in_place(v, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace apple
