#include "shearcell/analysis/saturating_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Dense>

namespace shearcell::analysis {
namespace {

struct Data {
  const std::vector<double>& x;
  const std::vector<double>& y;
  std::vector<double> w;  // 1 / sigma^2
};

/// The best A, B for a fixed C under A > 0, 0 <= B <= A, and its chi^2.
struct LinearPart {
  double a = 0, b = 0, chi2 = std::numeric_limits<double>::infinity();
  bool b_at_bound = false;  ///< B = 0 or B = A
};

double chi2_of(const Data& d, double a, double b, double c) {
  double s = 0;
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const double r = d.y[k] - (a - b * std::exp(-c * d.x[k]));
    s += d.w[k] * r * r;
  }
  return s;
}

LinearPart best_linear(const Data& d, double c) {
  // Weighted sums for y = A - B e, e = exp(-c x).
  double sw = 0, se = 0, see = 0, sy = 0, sey = 0;
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const double e = std::exp(-c * d.x[k]);
    sw += d.w[k];
    se += d.w[k] * e;
    see += d.w[k] * e * e;
    sy += d.w[k] * d.y[k];
    sey += d.w[k] * e * d.y[k];
  }
  LinearPart best;
  auto consider = [&](double a, double b, bool at_bound) {
    if (!(a > 0) || b < 0 || b > a || !std::isfinite(a) || !std::isfinite(b)) return;
    const double chi2 = chi2_of(d, a, b, c);
    if (chi2 < best.chi2) best = {a, b, chi2, at_bound};
  };
  // Unconstrained: [sw -se; -se see] [A; B] = [sy; -sey].
  const double det = sw * see - se * se;
  if (std::abs(det) > 1e-14 * sw * see) {
    consider((sy * see - se * sey) / det, (sy * se - sw * sey) / det, false);
  }
  // The two faces of the bounds: B = 0 (a constant) and B = A (A (1 - e)).
  consider(sy / sw, 0.0, true);
  double sff = 0, sfy = 0;
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const double f = 1 - std::exp(-c * d.x[k]);
    sff += d.w[k] * f * f;
    sfy += d.w[k] * f * d.y[k];
  }
  if (sff > 0) consider(sfy / sff, sfy / sff, true);
  return best;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

SaturatingFit fit_saturating_exponential(const std::vector<double>& x, const std::vector<double>& y,
                                         const std::vector<double>& sigma) {
  SaturatingFit out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.a_error = out.b_error = out.c_error = out.reduced_chi2 = nan;
  const std::size_t n = x.size();
  if (y.size() != n || (!sigma.empty() && sigma.size() != n)) {
    out.message = "x, y and sigma must have the same length";
    return out;
  }
  if (n < static_cast<std::size_t>(kSaturatingFitMinPoints)) {
    out.message = "needs at least " + std::to_string(kSaturatingFitMinPoints) +
                  " points to fit A - B exp(-C x) with a goodness of fit (3 parameters + 1), got " +
                  std::to_string(n);
    return out;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(x[k]) || !std::isfinite(y[k])) {
      out.message = "point " + std::to_string(k) + " is not finite";
      return out;
    }
  }
  bool sigma_known = false, sigma_zero = true;
  for (double s : sigma) {
    if (!std::isfinite(s) || s < 0) {
      out.message = "sigma must be finite and >= 0";
      return out;
    }
    if (s > 0) sigma_known = true;
    if (s != 0) sigma_zero = false;
  }
  if (sigma_known && !sigma_zero) {
    for (double s : sigma) {
      if (s == 0) {
        out.message = "sigma must be all > 0 or all zero (unknown)";
        return out;
      }
    }
  }
  Data d{x, y, std::vector<double>(n, 1.0)};
  if (sigma_known) {
    for (std::size_t k = 0; k < n; ++k) d.w[k] = 1.0 / (sigma[k] * sigma[k]);
  }
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  const double xrange = sorted.back() - sorted.front();
  double gap = std::numeric_limits<double>::infinity();
  std::size_t distinct = 1;
  for (std::size_t k = 1; k < n; ++k) {
    const double g = sorted[k] - sorted[k - 1];
    if (g > 1e-12 * std::max(1.0, std::abs(sorted[k]))) {
      gap = std::min(gap, g);
      ++distinct;
    }
  }
  if (!(xrange > 0)) {
    out.message = "all x are equal: C is undetermined";
    return out;
  }
  if (distinct < 3) {
    out.message = "only " + std::to_string(distinct) + " distinct x: C is undetermined";
    return out;
  }
  out.c_min = 0.1 / xrange;
  out.c_max = 20.0 / gap;
  out.dof = static_cast<int>(n) - 3;

  // chi^2(C) with A, B at their bounded optimum: log grid, then golden section around the
  // best grid point.
  const int grid = 200;
  const double lmin = std::log(out.c_min), lmax = std::log(out.c_max);
  auto at = [&](double lc) { return best_linear(d, std::exp(lc)).chi2; };
  int best_k = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= grid; ++k) {
    const double c2 = at(lmin + (lmax - lmin) * k / grid);
    if (c2 < best) {
      best = c2;
      best_k = k;
    }
  }
  if (best_k < 0) {
    out.message = "no A > 0, 0 <= B <= A fits the data (are the values positive?)";
    return out;
  }
  double lo = lmin + (lmax - lmin) * std::max(best_k - 1, 0) / grid;
  double hi = lmin + (lmax - lmin) * std::min(best_k + 1, grid) / grid;
  const double phi = (std::sqrt(5.0) - 1) / 2;
  double l1 = hi - phi * (hi - lo), l2 = lo + phi * (hi - lo);
  double f1 = at(l1), f2 = at(l2);
  for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
    if (f1 < f2) {
      hi = l2;
      l2 = l1;
      f2 = f1;
      l1 = hi - phi * (hi - lo);
      f1 = at(l1);
    } else {
      lo = l1;
      l1 = l2;
      f1 = f2;
      l2 = lo + phi * (hi - lo);
      f2 = at(l2);
    }
  }
  double lc = 0.5 * (lo + hi);
  if (at(lc) > best) lc = lmin + (lmax - lmin) * best_k / grid;
  const double c = std::exp(lc);
  const LinearPart lin = best_linear(d, c);
  out.a = lin.a;
  out.b = lin.b;
  out.c = c;
  out.chi2 = lin.chi2;
  out.reduced_chi2 = out.chi2 / out.dof;

  // On a bound the minimum is not a stationary point and the covariance means nothing.
  if (lin.b_at_bound || lin.b <= 1e-9 * lin.a) {
    out.message = lin.b <= 1e-9 * lin.a
                      ? "B = 0: the data show no saturating rise"
                      : "B = A: the fit passes through zero at x = 0, on the bound B <= A";
    return out;
  }
  const double edge = 1e-3 * (lmax - lmin);
  if (lc - lmin < edge) {
    out.message = "C at its lower bound " + fmt(out.c_min) +
                  ": the data are a straight line, B and C cannot be told apart";
    return out;
  }
  if (lmax - lc < edge) {
    out.message = "C at its upper bound " + fmt(out.c_max) +
                  ": the decay is over before the second value, C is undetermined";
    return out;
  }
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double e = std::exp(-c * x[k]);
    const Eigen::Vector3d j(1.0, -e, out.b * x[k] * e);
    h += d.w[k] * j * j.transpose();
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(h);
  if (!lu.isInvertible() || !(lu.rcond() > 1e-12)) {
    out.message = "singular covariance: the data do not determine A, B and C separately";
    return out;
  }
  Eigen::Matrix3d cov = lu.inverse();
  if (!sigma_known) cov *= out.reduced_chi2;
  out.a_error = std::sqrt(cov(0, 0));
  out.b_error = std::sqrt(cov(1, 1));
  out.c_error = std::sqrt(cov(2, 2));
  if (!std::isfinite(out.a_error + out.b_error + out.c_error)) {
    out.message = "the covariance is not finite";
    return out;
  }
  out.converged = true;
  if (sigma_known && out.reduced_chi2 > 3) {
    out.message = "reduced chi^2 = " + fmt(out.reduced_chi2) +
                  ": the points scatter more than their error bars about the curve";
  }
  return out;
}

nlohmann::json to_json(const SaturatingFit& f) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"converged", f.converged},
          {"a", num(f.a)},
          {"b", num(f.b)},
          {"c", num(f.c)},
          {"a_error", num(f.a_error)},
          {"b_error", num(f.b_error)},
          {"c_error", num(f.c_error)},
          {"chi2", num(f.chi2)},
          {"dof", f.dof},
          {"reduced_chi2", num(f.reduced_chi2)},
          {"c_range", {num(f.c_min), num(f.c_max)}},
          {"message", f.message}};
}

}  // namespace shearcell::analysis
