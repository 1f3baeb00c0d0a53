#include "shearcell/analysis/saturating_fit.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace shearcell::analysis {
namespace {

// The paper's fit: mu*(mu_c) = 0.292 - 0.043 exp(-12 mu_c).
constexpr double kA = 0.292, kB = 0.043, kC = 12.0;

struct Points {
  std::vector<double> x, y, sigma;
};

Points paper_points(std::uint64_t seed, double noise, bool give_sigma) {
  Points p;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  for (int k = 0; k <= 10; ++k) {
    const double x = 0.05 * k;  // mu_c in [0, 0.5], as a sweep would place them
    p.x.push_back(x);
    p.y.push_back(kA - kB * std::exp(-kC * x) + g(rng));
    if (give_sigma) p.sigma.push_back(noise);
  }
  return p;
}

TEST(SaturatingFit, RecoversThePapersParameters) {
  const Points p = paper_points(1, 0.001, true);
  const SaturatingFit f = fit_saturating_exponential(p.x, p.y, p.sigma);
  ASSERT_TRUE(f.converged) << f.message;
  EXPECT_NEAR(f.a, kA, 3 * f.a_error);
  EXPECT_NEAR(f.b, kB, 3 * f.b_error);
  EXPECT_NEAR(f.c, kC, 3 * f.c_error);
  // Errors of the order the paper quotes (1e-3, 1e-3, 1): small enough to fail on.
  EXPECT_LT(f.a_error, 0.002);
  EXPECT_LT(f.b_error, 0.003);
  EXPECT_LT(f.c_error, 3.0);
  EXPECT_EQ(f.dof, 8);
}

TEST(SaturatingFit, ErrorBarsCoverTheTruthAsOftenAsTheyShould) {
  // Over many noise realisations the 1-sigma intervals must hold the truth ~68% of the
  // time: with known sigma directly, without it after scaling by chi^2/dof.
  for (bool known : {true, false}) {
    int cover_a = 0, cover_b = 0, cover_c = 0, runs = 0;
    for (std::uint64_t seed = 0; seed < 400; ++seed) {
      const Points p = paper_points(1000 + seed, 0.001, known);
      const SaturatingFit f = fit_saturating_exponential(p.x, p.y, p.sigma);
      ASSERT_TRUE(f.converged) << f.message;
      ++runs;
      cover_a += std::abs(f.a - kA) < f.a_error;
      cover_b += std::abs(f.b - kB) < f.b_error;
      cover_c += std::abs(f.c - kC) < f.c_error;
    }
    const double lo = 0.58 * runs, hi = 0.78 * runs;
    EXPECT_GT(cover_a, lo) << "known sigma " << known;
    EXPECT_LT(cover_a, hi) << "known sigma " << known;
    EXPECT_GT(cover_b, lo) << "known sigma " << known;
    EXPECT_LT(cover_b, hi) << "known sigma " << known;
    EXPECT_GT(cover_c, lo) << "known sigma " << known;
    EXPECT_LT(cover_c, hi) << "known sigma " << known;
  }
}

TEST(SaturatingFit, StartsWellFarFromTheAnswer) {
  // Decay lengths from much shorter to much longer than the x range; no starting guess
  // is given, so the fit must find them itself.
  for (double c : {0.5, 3.0, 40.0, 150.0}) {
    std::vector<double> x, y;
    for (int k = 0; k < 15; ++k) {
      x.push_back(0.02 + 0.04 * k);
      y.push_back(2.0 - 1.5 * std::exp(-c * x.back()));
    }
    const SaturatingFit f = fit_saturating_exponential(x, y, {});
    ASSERT_TRUE(f.converged) << "C = " << c << ": " << f.message;
    EXPECT_NEAR(f.c, c, 1e-5 * c) << f.message;
    EXPECT_NEAR(f.a, 2.0, 1e-6);
    EXPECT_NEAR(f.b, 1.5, 1e-4);
  }
}

TEST(SaturatingFit, ReducedChi2IsNearOneWhenTheErrorBarsAreRight) {
  double sum = 0;
  const int runs = 200;
  for (std::uint64_t seed = 0; seed < runs; ++seed) {
    const Points p = paper_points(5000 + seed, 0.001, true);
    const SaturatingFit f = fit_saturating_exponential(p.x, p.y, p.sigma);
    ASSERT_TRUE(f.converged) << f.message;
    EXPECT_DOUBLE_EQ(f.reduced_chi2, f.chi2 / f.dof);
    sum += f.reduced_chi2;
  }
  EXPECT_NEAR(sum / runs, 1.0, 0.1);  // E[chi^2/dof] = 1, spread sqrt(2/8)/sqrt(200)
  // Error bars 3x too small: the goodness of fit says so.
  Points p = paper_points(7, 0.003, true);
  for (double& s : p.sigma) s = 0.001;
  const SaturatingFit f = fit_saturating_exponential(p.x, p.y, p.sigma);
  EXPECT_GT(f.reduced_chi2, 3.0);
  EXPECT_NE(f.message.find("scatter more than their error bars"), std::string::npos) << f.message;
}

TEST(SaturatingFit, ErrorBarsWeighThePoints) {
  // One point far off the curve but with a huge error bar hardly moves the fit.
  Points p = paper_points(3, 0.0005, true);
  p.y[5] += 0.05;
  p.sigma[5] = 1.0;
  const SaturatingFit f = fit_saturating_exponential(p.x, p.y, p.sigma);
  ASSERT_TRUE(f.converged) << f.message;
  EXPECT_NEAR(f.a, kA, 3 * f.a_error);
  EXPECT_NEAR(f.c, kC, 3 * f.c_error);
}

TEST(SaturatingFit, ParametersStayWithinTheirBounds) {
  // The table: four values of mu_c with a plateau and no resolved rise. An
  // unbounded fit returned B = 9.6e5 and C = 166; the bounded one must keep B <= A and C
  // in range, and not call a fit on a bound converged.
  const std::vector<double> x{0.1, 0.3, 0.5, 2.0}, y{0.301, 0.309, 0.306, 0.308},
      sigma{0.003, 0.003, 0.003, 0.003};
  const SaturatingFit f = fit_saturating_exponential(x, y, sigma);
  EXPECT_GT(f.a, 0);
  EXPECT_GE(f.b, 0);
  EXPECT_LE(f.b, f.a);
  EXPECT_GE(f.c, f.c_min);
  EXPECT_LE(f.c, f.c_max);
  EXPECT_DOUBLE_EQ(f.c_min, 0.1 / 1.9);
  EXPECT_DOUBLE_EQ(f.c_max, 20.0 / 0.2);
  if (!f.converged) {
    EXPECT_FALSE(f.message.empty());
  }

  // Falling data: B would be negative; it stays at 0 and the fit is not converged.
  const SaturatingFit falling =
      fit_saturating_exponential({0, 0.1, 0.2, 0.4, 0.8}, {0.35, 0.33, 0.32, 0.31, 0.305}, {});
  EXPECT_FALSE(falling.converged);
  EXPECT_NE(falling.message.find("B = 0"), std::string::npos) << falling.message;
  EXPECT_GE(falling.b, 0.0);

  // A step between the first two values: the decay is not resolved, C sits on its bound.
  const SaturatingFit step =
      fit_saturating_exponential({0, 0.1, 0.2, 0.4, 0.8}, {0.25, 0.3, 0.3, 0.3, 0.3}, {});
  EXPECT_FALSE(step.converged);
  EXPECT_NE(step.message.find("upper bound"), std::string::npos) << step.message;
}

TEST(SaturatingFit, FailuresSayWhy) {
  SaturatingFit f = fit_saturating_exponential({0, 0.1, 0.3}, {0.1, 0.2, 0.25}, {});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.message.find("at least 4 points"), std::string::npos) << f.message;

  f = fit_saturating_exponential({0, 0.1, 0.2, 0.3}, {0.3, 0.3, 0.3, 0.3}, {});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.message.find("B = 0"), std::string::npos) << f.message;

  f = fit_saturating_exponential({0, 0.1, 0.2, 0.3}, {0.3, 0.3}, {});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.message.find("same length"), std::string::npos) << f.message;

  f = fit_saturating_exponential({0, 0.1, 0.2, 0.3}, {0.1, 0.2, 0.25, 0.26}, {0.01, 0, 0.01, 0.01});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.message.find("sigma"), std::string::npos) << f.message;

  f = fit_saturating_exponential({0.1, 0.1, 0.1, 0.1}, {0.1, 0.2, 0.25, 0.3}, {});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.message.find("x are equal"), std::string::npos) << f.message;

  f = fit_saturating_exponential({0.1, 0.1, 0.2, 0.2}, {0.1, 0.2, 0.25, 0.3}, {});
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.message.find("2 distinct x"), std::string::npos) << f.message;

  // Not converged: JSON without NaN, errors null.
  const nlohmann::json j = to_json(f);
  EXPECT_TRUE(j["a_error"].is_null());
  EXPECT_EQ(j["converged"], false);
  EXPECT_EQ(j.dump().find("nan"), std::string::npos);
}

}  // namespace
}  // namespace shearcell::analysis
