#include "shearcell/analysis/critical_state_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace shearcell::analysis {

double student_t_two_sided_p(double t, int dof) {
  if (std::isnan(t)) return 1.0;
  if (std::isinf(t)) return 0.0;
  if (dof < 1) return 1.0;
  const double theta = std::atan(std::abs(t) / std::sqrt(static_cast<double>(dof)));
  const double s = std::sin(theta), c = std::cos(theta), c2 = c * c;
  // A(t|dof) = P(|T| < t) as a finite series in cos(theta).
  double a = 0;
  if (dof % 2 == 1) {
    double term = c, sum = dof > 1 ? c : 0.0;
    for (int k = 3; k <= dof - 2; k += 2) {
      term *= c2 * (k - 1) / k;
      sum += term;
    }
    a = 2.0 / std::numbers::pi * (theta + s * sum);
  } else {
    double term = 1, sum = 1;
    for (int k = 2; k <= dof - 2; k += 2) {
      term *= c2 * (k - 1) / k;
      sum += term;
    }
    a = s * sum;
  }
  return std::clamp(1.0 - a, 0.0, 1.0);
}

namespace {

struct Line {
  double slope = 0, intercept = 0, sxx = 0;
};

Line fit_line(std::span<const double> x, std::span<const double> y) {
  const double n = static_cast<double>(x.size());
  double xm = 0, ym = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    xm += x[k];
    ym += y[k];
  }
  xm /= n;
  ym /= n;
  Line l;
  double sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    l.sxx += (x[k] - xm) * (x[k] - xm);
    sxy += (x[k] - xm) * (y[k] - ym);
  }
  l.slope = l.sxx > 0 ? sxy / l.sxx : 0.0;
  l.intercept = ym - l.slope * xm;
  return l;
}

/// The p-value of a t-test of `value` against `error`; a noise-free series (error zero
/// relative to its scale) rejects any change at all.
double p_value(double value, double error, double scale, int dof) {
  if (!(error > 1e-13 * scale)) return std::abs(value) > 1e-12 * scale ? 0.0 : 1.0;
  return student_t_two_sided_p(value / error, dof);
}

/// Statistical inefficiency tau = 1 + 2 sum_t rho(t) of a zero-mean series, the sum cut at
/// the first lag M >= 5 tau(M) (Sokal's automatic window), raised by its own standard
/// error. Why not the blocking estimate used for the error bars: on a few hundred records
/// its plateau rests on ~8 blocks, and its tau scatters by +-50% (3 to 14 for a true 9),
/// which the t test would read as trends.
double integrated_inefficiency(std::span<const double> r) {
  const std::size_t n = r.size();
  double c0 = 0;
  for (double v : r) c0 += v * v;
  if (!(c0 > 0)) return 1.0;
  double tau = 1.0;
  std::size_t window = 0;
  for (std::size_t t = 1; t < n / 2; ++t) {
    double ct = 0;
    for (std::size_t k = 0; k + t < n; ++k) ct += r[k] * r[k + t];
    tau += 2.0 * ct / c0;
    window = t;
    if (static_cast<double>(t) >= 5.0 * tau) break;
  }
  // Its relative error is sqrt(2 (2M + 1) / n) (Sokal); the test takes the upper end, so
  // that an underestimated correlation does not read as a trend.
  const double relative_error =
      std::sqrt(2.0 * (2.0 * static_cast<double>(window) + 1.0) / static_cast<double>(n));
  return std::max(tau, 1.0) * (1.0 + relative_error);
}

/// The noise of one series, measured once over the reference window (the last half of the
/// run, at least min_window_strain): its scatter about a straight line and the statistical
/// inefficiency of that scatter. Why once and not per candidate: a line fitted across a
/// transient leaves residuals that read as large, correlated noise, and would hide the
/// very transient the tests look for.
struct Noise {
  double sigma = 0;         ///< standard deviation of one record about the line
  double inefficiency = 1;  ///< records per independent record
  int dof = 0;              ///< of the estimate: independent records - 2
  std::int64_t records = 0;
};

Noise noise_of(std::span<const double> x, std::span<const double> y) {
  Noise out;
  const Line line = fit_line(x, y);
  const std::size_t n = y.size();
  std::vector<double> residual(n);
  double ss = 0;
  for (std::size_t k = 0; k < n; ++k) {
    residual[k] = y[k] - line.intercept - line.slope * x[k];
    ss += residual[k] * residual[k];
  }
  out.records = static_cast<std::int64_t>(n);
  out.sigma = std::sqrt(ss / std::max(static_cast<double>(n) - 2, 1.0));
  double scale = 0;
  for (double v : y) scale = std::max(scale, std::abs(v));
  // A noise-free series (residuals at rounding level) has no correlation to speak of.
  out.inefficiency = out.sigma > 1e-12 * scale ? integrated_inefficiency(residual) : 1.0;
  out.dof = static_cast<int>(std::floor(static_cast<double>(n) / out.inefficiency)) - 2;
  return out;
}

StationarityTest test_series(const char* name, std::span<const double> x, std::span<const double> y,
                             const Noise& noise, const CriticalStateOptions& o) {
  StationarityTest t;
  t.observable = name;
  t.sigma = noise.sigma;
  t.inefficiency = noise.inefficiency;
  t.reference_records = noise.records;
  t.dof = noise.dof;
  const std::size_t n = y.size();
  if (noise.dof < o.min_independent - 2) {
    t.slope_p = t.half_p = t.first_half_slope_p = std::numeric_limits<double>::quiet_NaN();
    return t;
  }
  double scale = 0;
  for (double v : y) scale = std::max(scale, std::abs(v));
  // Slope against strain; its error from the reference noise, inflated by the
  // inefficiency since neighbouring records are correlated.
  const Line line = fit_line(x, y);
  t.slope = line.slope;
  t.slope_error = line.sxx > 0 ? noise.sigma * std::sqrt(noise.inefficiency / line.sxx) : 0.0;
  const double window = x.back() - x.front();
  t.slope_p = p_value(t.slope * window, t.slope_error * window, scale, noise.dof);
  // The two halves (by records) must agree in their means.
  const std::size_t h = n / 2;
  double m1 = 0, m2 = 0;
  for (std::size_t k = 0; k < h; ++k) m1 += y[k];
  for (std::size_t k = h; k < n; ++k) m2 += y[k];
  m1 /= static_cast<double>(h);
  m2 /= static_cast<double>(n - h);
  t.half_difference = m2 - m1;
  t.half_difference_error =
      noise.sigma * std::sqrt(noise.inefficiency *
                              (1.0 / static_cast<double>(h) + 1.0 / static_cast<double>(n - h)));
  t.half_p = p_value(t.half_difference, t.half_difference_error, scale, noise.dof);
  // A window centred on a peak has no slope and equal halves by symmetry; its first half
  // still has a slope.
  const Line first = fit_line(x.first(h), y.first(h));
  t.first_half_slope = first.slope;
  t.first_half_slope_error =
      first.sxx > 0 ? noise.sigma * std::sqrt(noise.inefficiency / first.sxx) : 0.0;
  const double first_window = x[h - 1] - x.front();
  t.first_half_slope_p = p_value(t.first_half_slope * first_window,
                                 t.first_half_slope_error * first_window, scale, noise.dof);
  t.passed = t.slope_p >= o.alpha && t.half_p >= o.alpha && t.first_half_slope_p >= o.alpha;
  return t;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// "e falls by 0.012 (slope -0.021 +- 0.004 per strain, p = 1e-05)" and the like.
std::string describe_failure(const StationarityTest& t, double alpha) {
  const std::string& n = t.observable;
  if (std::isnan(t.slope_p)) {
    return n + " is correlated over " + fmt(t.inefficiency) +
           " records: " + std::to_string(t.reference_records) +
           " records hold too few independent samples to judge";
  }
  if (t.slope_p < alpha) {
    return n + (t.slope > 0 ? " rises" : " falls") + " (slope " + fmt(t.slope) + " +- " +
           fmt(t.slope_error) + " per strain, p = " + fmt(t.slope_p) + " < " + fmt(alpha) + ")";
  }
  if (t.first_half_slope_p < alpha) {
    return n + (t.first_half_slope > 0 ? " rises" : " falls") + " over the first half (slope " +
           fmt(t.first_half_slope) + " +- " + fmt(t.first_half_slope_error) +
           " per strain, p = " + fmt(t.first_half_slope_p) + " < " + fmt(alpha) + ")";
  }
  return n + ": the second half differs from the first by " + fmt(t.half_difference) + " +- " +
         fmt(t.half_difference_error) + " (p = " + fmt(t.half_p) + " < " + fmt(alpha) + ")";
}

}  // namespace

CriticalStateWindow detect_critical_state(std::span<const ObservableRecord> records,
                                          double sheared_strain,
                                          const CriticalStateOptions& options) {
  CriticalStateWindow w;
  w.sheared_strain = sheared_strain;
  w.alpha = options.alpha;
  const std::size_t n = records.size();
  if (n == 0) {
    w.reason = "no shear records yet";
    return w;
  }
  const auto min_records = static_cast<std::size_t>(std::max<std::int64_t>(options.min_records, 8));
  const double min_strain = options.min_window_strain;
  if (n < min_records) {
    w.reason = "only " + std::to_string(n) + " shear records; the window needs at least " +
               std::to_string(min_records);
    return w;
  }
  std::vector<double> strain(n);
  constexpr std::size_t kSeries = 3;
  const std::array<const char*, kSeries> names{"void_ratio", "p", "q_over_p"};
  std::array<std::vector<double>, kSeries> values;
  for (auto& v : values) v.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    strain[k] = records[k].strain;
    values[0][k] = records[k].void_ratio;
    values[1][k] = records[k].p;
    values[2][k] = records[k].q_over_p;
  }
  const double last = strain.back();
  // The latest start that still leaves a long enough window.
  std::size_t k_max = n - min_records;
  while (k_max > 0 && last - strain[k_max] < min_strain) --k_max;
  if (last - strain[k_max] < min_strain * (1 - 1e-9)) {
    w.reason = "sheared strain " + fmt(sheared_strain) +
               " is too short: the critical-state window needs at least " + fmt(min_strain) +
               " of strain and " + std::to_string(min_records) + " records";
    return w;
  }

  // The reference window: the shortest window, or the last reference_fraction of the run
  // when that is longer (more records, a steadier estimate of the noise's correlation).
  std::size_t k_ref = k_max;
  const double ref_strain = options.reference_fraction * (last - strain.front());
  while (k_ref > 0 && last - strain[k_ref - 1] <= ref_strain) --k_ref;
  std::array<Noise, kSeries> noise;
  for (std::size_t s = 0; s < kSeries; ++s) {
    noise[s] = noise_of({strain.data() + k_ref, n - k_ref}, {values[s].data() + k_ref, n - k_ref});
  }
  auto tests_from = [&](std::size_t begin) {
    std::vector<StationarityTest> out;
    const std::span<const double> x(strain.data() + begin, n - begin);
    for (std::size_t s = 0; s < kSeries; ++s) {
      out.push_back(
          test_series(names[s], x, {values[s].data() + begin, n - begin}, noise[s], options));
    }
    return out;
  };
  auto all_pass = [](const std::vector<StationarityTest>& tests) {
    return std::all_of(tests.begin(), tests.end(), [](const auto& t) { return t.passed; });
  };

  // The loading ramp from the isotropic state is not part of the critical state, even
  // when it is too short for the tests to see in noisy data (a few records of a 0.3-strain
  // window): the window starts once q/p has first reached its level in the reference window
  // (its mean less three times one record's scatter). A ramp that has not ended by the
  // latest start of a long enough window leaves no window yet: a run stopped by
  // until.critical_state at the first strain that allows one (0.3) had only its unsheared
  // first record (q/p 0.06) to start from, and took it.
  double reference_q = 0;
  for (std::size_t k = k_ref; k < n; ++k) reference_q += values[2][k];
  reference_q /= static_cast<double>(n - k_ref);
  const double loaded_level = reference_q - 3 * noise[2].sigma;
  std::size_t k_loaded = 0;
  while (k_loaded <= k_max && values[2][k_loaded] < loaded_level) ++k_loaded;
  if (k_loaded > k_max) {
    w.reason = "the loading ramp (q/p below " + fmt(loaded_level) +
               ") lasts past the latest start of a " + fmt(min_strain) +
               "-strain window: shear further";
    return w;
  }

  // Longest first: the first start that passes gives the longest stationary window.
  const std::size_t candidates = static_cast<std::size_t>(std::max(options.max_candidates, 2));
  const std::size_t stride = std::max<std::size_t>(1, (k_max + candidates) / candidates);
  for (std::size_t k = k_loaded;; k += stride) {
    if (k > k_max) k = k_max;
    std::vector<StationarityTest> tests = tests_from(k);
    if (all_pass(tests)) {
      w.reached = true;
      w.begin_index = static_cast<std::int64_t>(k);
      w.strain_begin = strain[k];
      w.strain_end = last;
      w.records = static_cast<std::int64_t>(n - k);
      w.tests = std::move(tests);
      w.reason = "e, p and q/p are stationary (slope, halves and first-half slope tests, p >= " +
                 fmt(options.alpha) + ") from strain " + fmt(w.strain_begin) + " to " +
                 fmt(w.strain_end) + " (" + std::to_string(w.records) + " records)";
      return w;
    }
    if (k == k_max) {
      w.tests = std::move(tests);
      break;
    }
  }
  std::string list;
  for (const StationarityTest& t : w.tests) {
    if (t.passed) continue;
    list += (list.empty() ? "" : "; ") + describe_failure(t, options.alpha);
  }
  w.reason = "no critical state yet: over the last " + fmt(last - strain[k_max]) + " of strain (" +
             std::to_string(n - k_max) + " records, the shortest window) " + list;
  return w;
}

}  // namespace shearcell::analysis
