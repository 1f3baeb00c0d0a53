#include "shearcell/analysis/critical_state_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "shearcell/analysis/block_average.h"

namespace shearcell::analysis {
namespace {

/// Two-sided Student-t quantile with the tail probability of z Gaussian sigmas
/// (Cornish-Fisher expansion in 1/dof; within a few per cent of the exact value for
/// dof >= 4, which is all the detector relies on).
double t_quantile(double z, double dof) {
  dof = std::max(dof, 1.0);
  const double z2 = z * z, z3 = z2 * z, z5 = z3 * z2, z7 = z5 * z2;
  const double g1 = (z3 + z) / 4.0;
  const double g2 = (5 * z5 + 16 * z3 + 3 * z) / 96.0;
  const double g3 = (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / 384.0;
  return z + g1 / dof + g2 / (dof * dof) + g3 / (dof * dof * dof);
}

struct Trend {
  bool significant = false;
  double slope = 0;
  double t = 0;
};

/// Least-squares slope of y against x over [begin, end), and sum (x - <x>)^2.
void slope_of(const std::vector<double>& x, const std::vector<double>& y, std::size_t begin,
              std::size_t end, double& slope, double& sxx, double& intercept) {
  const double n = static_cast<double>(end - begin);
  double xm = 0, ym = 0;
  for (std::size_t k = begin; k < end; ++k) {
    xm += x[k];
    ym += y[k];
  }
  xm /= n;
  ym /= n;
  double sxy = 0;
  sxx = 0;
  for (std::size_t k = begin; k < end; ++k) {
    sxx += (x[k] - xm) * (x[k] - xm);
    sxy += (x[k] - xm) * (y[k] - ym);
  }
  slope = sxx > 0 ? sxy / sxx : 0.0;
  intercept = ym - slope * xm;
}

/// The noise of a series: its scatter about a straight line and the statistical
/// inefficiency of that scatter (block averaging), measured over the reference window.
struct Noise {
  double sigma = 0;  ///< standard deviation of one record about the line
  double tau = 1;    ///< records per independent record
  double dof = 1;    ///< of the estimate: n / tau - 2
};

Noise noise_of(const std::vector<double>& x, const std::vector<double>& y, std::size_t begin,
               std::size_t end) {
  Noise out;
  double slope = 0, sxx = 0, intercept = 0;
  slope_of(x, y, begin, end, slope, sxx, intercept);
  std::vector<double> residual(end - begin);
  double ss = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const double r = y[k] - intercept - slope * x[k];
    residual[k - begin] = r;
    ss += r * r;
  }
  const double n = static_cast<double>(end - begin);
  out.sigma = std::sqrt(ss / std::max(n - 2, 1.0));
  const BlockAverage blocks = block_average(residual);
  out.tau = std::isfinite(blocks.inefficiency) ? std::max(1.0, blocks.inefficiency) : 1.0;
  out.dof = std::max(n / out.tau - 2, 1.0);
  return out;
}

/// Is there a trend of y against x over [begin, end)? The slope's error comes from the
/// reference noise, inflated by its inefficiency since neighbouring records are correlated.
Trend trend(const std::vector<double>& x, const std::vector<double>& y, std::size_t begin,
            std::size_t end, const Noise& noise, double sigmas) {
  Trend out;
  double sxx = 0, intercept = 0;
  slope_of(x, y, begin, end, out.slope, sxx, intercept);
  if (!(sxx > 0)) return out;
  const double se = noise.sigma * std::sqrt(noise.tau / sxx);
  if (!(se > 0)) {
    // A noise-free series: any change at all over the window is a trend.
    double scale = 0;
    for (std::size_t k = begin; k < end; ++k) scale = std::max(scale, std::abs(y[k]));
    const double change = std::abs(out.slope) * (x[end - 1] - x[begin]);
    out.significant = change > 1e-12 * std::max(scale, 1e-300);
    out.t =
        out.significant ? std::copysign(std::numeric_limits<double>::infinity(), out.slope) : 0.0;
    return out;
  }
  out.t = out.slope / se;
  out.significant = std::abs(out.t) > t_quantile(sigmas, noise.dof);
  return out;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

struct Series {
  const char* name;
  std::vector<double> values;
  Noise noise;
};

}  // namespace

CriticalStateWindow detect_critical_state(std::span<const ObservableRecord> records,
                                          double sheared_strain,
                                          const CriticalStateOptions& options) {
  CriticalStateWindow w;
  w.sheared_strain = sheared_strain;
  const std::size_t n = records.size();
  if (n == 0) {
    w.reason = "no shear records yet";
    return w;
  }
  const auto min_records = static_cast<std::size_t>(std::max<std::int64_t>(options.min_records, 3));
  const double min_strain =
      std::max(options.min_window_strain, options.min_window_fraction * sheared_strain);
  if (n < min_records) {
    w.reason = "only " + std::to_string(n) + " shear records; the window needs at least " +
               std::to_string(min_records);
    return w;
  }
  std::vector<double> strain(n);
  std::array<Series, 3> series{Series{"e", {}, {}}, Series{"p", {}, {}}, Series{"q", {}, {}}};
  for (auto& s : series) s.values.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    strain[k] = records[k].strain;
    series[0].values[k] = records[k].void_ratio;
    series[1].values[k] = records[k].p;
    series[2].values[k] = records[k].q;
  }
  const double last = strain.back();
  // The latest start that still leaves a long enough window.
  std::size_t k_max = n - min_records;
  while (k_max > 0 && last - strain[k_max] < min_strain) --k_max;
  if (last - strain[k_max] < min_strain) {
    w.reason = "sheared strain " + fmt(sheared_strain) +
               " is too short: the critical-state window needs at least " + fmt(min_strain) +
               " of strain and " + std::to_string(min_records) + " records";
    return w;
  }

  // The noise is measured once, over the shortest window at the end: the part of the run
  // closest to the critical state. Measuring it over each candidate window instead would
  // count the misfit of a straight line to a transient as noise (and as correlation), and
  // so hide the very transient the test is looking for.
  for (Series& s : series) s.noise = noise_of(strain, s.values, k_max, n);

  auto passes = [&](std::size_t begin, std::vector<std::string>* trends) {
    bool ok = true;
    const std::size_t half = begin + (n - begin) / 2;
    for (const Series& s : series) {
      Trend t = trend(strain, s.values, begin, n, s.noise, options.significance_sigmas);
      // The first half guards against a window straddling a peak, whose overall slope
      // can vanish by symmetry.
      if (!t.significant && half - begin >= min_records / 2) {
        t = trend(strain, s.values, begin, half, s.noise, options.significance_sigmas);
      }
      if (t.significant) {
        ok = false;
        if (trends) {
          trends->push_back(std::string(s.name) +
                            (t.slope > 0 ? " still rising" : " still falling"));
        }
      }
    }
    return ok;
  };

  const std::size_t candidates = static_cast<std::size_t>(std::max(options.max_candidates, 2));
  const std::size_t stride = std::max<std::size_t>(1, (k_max + candidates) / candidates);
  for (std::size_t k = 0;; k += stride) {
    if (k > k_max) k = k_max;
    if (passes(k, nullptr)) {
      w.reached = true;
      w.begin_index = static_cast<std::int64_t>(k);
      w.strain_begin = strain[k];
      w.strain_end = last;
      w.records = static_cast<std::int64_t>(n - k);
      w.reason = "e, p and q show no significant trend (" + fmt(options.significance_sigmas) +
                 " sigma) from strain " + fmt(w.strain_begin) + " to " + fmt(w.strain_end) + " (" +
                 std::to_string(w.records) + " records)";
      return w;
    }
    if (k == k_max) break;
  }
  std::vector<std::string> trends;
  passes(k_max, &trends);
  std::string list;
  for (std::size_t k = 0; k < trends.size(); ++k) {
    list += (k == 0 ? "" : ", ") + trends[k];
  }
  w.reason = list + " over the last " + fmt(last - strain[k_max]) + " of strain (" +
             std::to_string(n - k_max) + " records): no critical state yet";
  return w;
}

}  // namespace shearcell::analysis
