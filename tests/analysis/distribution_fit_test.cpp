#include "shearcell/analysis/distribution_fit.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "model_distribution.h"
#include "shearcell/analysis/force_histogram.h"

namespace shearcell::analysis {
namespace {

using testing::ModelDistribution;

TEST(ForceHistogram, BinsTileTheRangeAndDensityIsNormalised) {
  for (std::size_t k = 0; k + 1 < ForceHistogram::kBins; ++k) {
    EXPECT_NEAR(ForceHistogram::upper_edge(k), ForceHistogram::lower_edge(k + 1), 1e-15);
    EXPECT_GT(ForceHistogram::center(k), ForceHistogram::lower_edge(k));
    EXPECT_LT(ForceHistogram::center(k), ForceHistogram::upper_edge(k));
  }
  EXPECT_DOUBLE_EQ(ForceHistogram::upper_edge(ForceHistogram::kLogBins - 1), 1.0);
  ForceHistogram h;
  std::mt19937_64 rng(3);
  std::exponential_distribution<double> ex(1.0);
  for (int k = 0; k < 10000; ++k) h.add(ex(rng));
  h.add(0.0);    // a zero force: counted, in no bin
  h.add(100.0);  // beyond the last bin
  EXPECT_EQ(h.total(), 10002);
  double integral = 0;
  std::int64_t binned = 0;
  for (std::size_t k = 0; k < ForceHistogram::kBins; ++k) {
    integral += h.density(k) * (ForceHistogram::upper_edge(k) - ForceHistogram::lower_edge(k));
    binned += h.count(k);
  }
  EXPECT_NEAR(integral, static_cast<double>(binned) / 10002.0, 1e-12);
  EXPECT_LE(binned, 10000);
}

TEST(DistributionFit, RecoversThePapersExponents) {
  // P ~ x^-0.16 below 1, exp(0.93 (1 - x)) above, samples taken as already normalised.
  const ModelDistribution model{-0.16, 0.93};
  std::mt19937_64 rng(2024);
  ForceHistogram h;
  for (int k = 0; k < 200000; ++k) h.add(model.sample(rng));
  const Distribution d = fit_distribution(h);
  EXPECT_TRUE(d.reason.empty()) << d.reason;
  EXPECT_EQ(d.samples, 200000);
  EXPECT_NEAR(d.alpha, -0.16, 3 * d.alpha_error);
  EXPECT_NEAR(d.beta, 0.93, 3 * d.beta_error);
  // The errors are small enough for the test to fail on a wrong exponent.
  EXPECT_LT(d.alpha_error, 0.02);
  EXPECT_LT(d.beta_error, 0.02);
  EXPECT_NEAR(d.alpha, -0.16, 0.03);
  EXPECT_NEAR(d.beta, 0.93, 0.03);
  ASSERT_EQ(d.bin_centers.size(), d.density.size());
  // At x -> 1 from below the density is C = 1 / (1/(1 + alpha) + 1/beta).
  const double c = 1.0 / (1.0 / 0.84 + 1.0 / 0.93);
  for (std::size_t k = 0; k < d.bin_centers.size(); ++k) {
    if (d.bin_centers[k] > 0.9 && d.bin_centers[k] < 1.0) {
      EXPECT_NEAR(d.density[k], c, 0.05 * c);
    }
  }
}

TEST(DistributionFit, OtherExponentsAreNotConfusedWithThePapers) {
  const ModelDistribution model{0.3, 2.0};
  std::mt19937_64 rng(99);
  ForceHistogram h;
  for (int k = 0; k < 100000; ++k) h.add(model.sample(rng));
  const Distribution d = fit_distribution(h);
  EXPECT_NEAR(d.alpha, 0.3, 3 * d.alpha_error);
  EXPECT_NEAR(d.beta, 2.0, 3 * d.beta_error);
  EXPECT_GT(std::abs(d.alpha + 0.16), 10 * d.alpha_error);
}

TEST(DistributionFit, EmptyHistogramSaysWhy) {
  const Distribution d = fit_distribution(ForceHistogram{});
  EXPECT_TRUE(std::isnan(d.alpha));
  EXPECT_TRUE(std::isnan(d.beta));
  EXPECT_EQ(d.reason, "no contacts recorded");
  ForceHistogram h;
  for (int k = 0; k < 100; ++k) h.add(0.5);  // one populated bin only
  const Distribution d1 = fit_distribution(h);
  EXPECT_TRUE(std::isnan(d1.alpha));
  EXPECT_NE(d1.reason.find("alpha"), std::string::npos);
  EXPECT_NE(d1.reason.find("beta"), std::string::npos);
}

}  // namespace
}  // namespace shearcell::analysis
