#include "shearcell/analysis/block_average.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace shearcell::analysis {
namespace {

/// x_t = phi x_{t-1} + eps_t, eps ~ N(0, 1), started in its stationary distribution.
std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> eps(0.0, 1.0);
  std::vector<double> x(n);
  double v = eps(rng) / std::sqrt(1 - phi * phi);
  for (auto& xi : x) {
    v = phi * v + eps(rng);
    xi = v;
  }
  return x;
}

/// Exact standard error of the mean of n samples of the stationary AR(1) process:
/// Var(mean) = (s^2/n) [1 + 2 sum_{k<n} (1 - k/n) phi^k], s^2 = 1/(1 - phi^2).
double ar1_sem(std::size_t n, double phi) {
  const double nn = static_cast<double>(n);
  double sum = 1, pk = 1;
  for (std::size_t k = 1; k < n; ++k) {
    pk *= phi;
    sum += 2 * (1 - static_cast<double>(k) / nn) * pk;
  }
  return std::sqrt(sum / (1 - phi * phi) / nn);
}

TEST(BlockAverage, Ar1StandardErrorMatchesTheAnalyticValue) {
  const std::size_t n = 1 << 16;
  const double phi = 0.9;
  const double exact = ar1_sem(n, phi);  // 0.0391, 4.36 x the naive value
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const auto x = ar1(n, phi, seed);
    const BlockAverage b = block_average(x);
    EXPECT_TRUE(b.plateau) << "seed " << seed;
    // The blocked estimate at its plateau has ~6% statistical error (128 blocks).
    EXPECT_NEAR(b.sem / exact, 1.0, 0.2) << "seed " << seed;
    // The naive error is off by sqrt((1 + phi)/(1 - phi)) = 4.36: the test can tell.
    EXPECT_LT(b.sem_naive / exact, 0.3);
    EXPECT_NEAR(b.inefficiency, 19.0, 8.0);
    EXPECT_NEAR(b.stddev, 1 / std::sqrt(1 - phi * phi), 0.1);
    const Estimate e = b.estimate();
    EXPECT_DOUBLE_EQ(e.error, 3 * b.sem);
    EXPECT_EQ(e.samples, static_cast<std::int64_t>(n));
    EXPECT_LT(std::abs(e.mean), e.error * 1.5);  // true mean 0, within the 3-sigma bar
  }
}

TEST(BlockAverage, UncorrelatedSeriesKeepsTheNaiveError) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(5.0, 2.0);
  std::vector<double> x(4096);
  for (auto& v : x) v = g(rng);
  const BlockAverage b = block_average(x);
  EXPECT_NEAR(b.sem, 2.0 / 64.0, 0.2 * 2.0 / 64.0);
  EXPECT_NEAR(b.mean, 5.0, 3 * 2.0 / 64.0);
}

TEST(BlockAverage, DegenerateSeries) {
  std::vector<double> empty;
  EXPECT_TRUE(std::isnan(block_average(empty).mean));
  std::vector<double> one{3.0};
  const BlockAverage b1 = block_average(one);
  EXPECT_EQ(b1.mean, 3.0);
  EXPECT_TRUE(std::isnan(b1.sem));
  std::vector<double> flat(100, 2.5);
  const BlockAverage bf = block_average(flat);
  EXPECT_EQ(bf.mean, 2.5);
  EXPECT_EQ(bf.sem, 0.0);
  EXPECT_EQ(bf.stddev, 0.0);
}

}  // namespace
}  // namespace shearcell::analysis
