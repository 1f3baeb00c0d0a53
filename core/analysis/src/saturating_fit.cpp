#include "shearcell/analysis/saturating_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace shearcell::analysis {
namespace {

using Params = Eigen::Vector3d;  // A, B, C

struct Data {
  const std::vector<double>& x;
  const std::vector<double>& y;
  std::vector<double> w;  // 1 / sigma^2
};

double chi2_of(const Data& d, const Params& p) {
  double s = 0;
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const double r = d.y[k] - (p[0] - p[1] * std::exp(-p[2] * d.x[k]));
    s += d.w[k] * r * r;
  }
  return s;
}

/// For fixed C the model is linear in A and B: solve those exactly. Scanning C on a log
/// grid and keeping the best gives starting values that do not depend on the user's guess.
bool linear_ab(const Data& d, double c, Params& p) {
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const Eigen::Vector2d j(1.0, -std::exp(-c * d.x[k]));
    h += d.w[k] * j * j.transpose();
    g += d.w[k] * j * d.y[k];
  }
  Eigen::FullPivLU<Eigen::Matrix2d> lu(h);
  if (!lu.isInvertible()) return false;
  const Eigen::Vector2d ab = lu.solve(g);
  p = Params(ab[0], ab[1], c);
  return std::isfinite(ab[0]) && std::isfinite(ab[1]);
}

}  // namespace

SaturatingFit fit_saturating_exponential(const std::vector<double>& x, const std::vector<double>& y,
                                         const std::vector<double>& sigma) {
  SaturatingFit out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = x.size();
  if (y.size() != n || (!sigma.empty() && sigma.size() != n)) {
    out.message = "x, y and sigma must have the same length";
    return out;
  }
  if (n < 3) {
    out.message = "need at least 3 points to fit A - B exp(-C x), got " + std::to_string(n);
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
  const auto [xmin_it, xmax_it] = std::minmax_element(x.begin(), x.end());
  const auto [ymin_it, ymax_it] = std::minmax_element(y.begin(), y.end());
  const double xrange = *xmax_it - *xmin_it;
  const double yscale = std::max(std::abs(*ymax_it), std::abs(*ymin_it));
  if (!(xrange > 0)) {
    out.message = "all x are equal: C is undetermined";
    return out;
  }
  if (!(*ymax_it - *ymin_it > 1e-12 * std::max(yscale, 1e-300))) {
    out.message = "y is flat: B and C are undetermined (A = " + std::to_string(y[0]) + ")";
    out.a = y[0];
    return out;
  }

  // Starting values: C on a log grid from 1e-2 to 1e3 decay lengths over the x range.
  Params p = Params::Zero();
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 100; ++k) {
    const double c = std::pow(10.0, -2.0 + 5.0 * k / 100.0) / xrange;
    Params trial;
    if (!linear_ab(d, c, trial)) continue;
    const double chi2 = chi2_of(d, trial);
    if (chi2 < best) {
      best = chi2;
      p = trial;
    }
  }
  if (!std::isfinite(best)) {
    out.message = "no starting values: the data do not constrain A and B";
    return out;
  }

  // Levenberg-Marquardt with Marquardt's diagonal scaling.
  auto normal_equations = [&](const Params& q, Eigen::Matrix3d& h, Eigen::Vector3d& g) {
    h.setZero();
    g.setZero();
    for (std::size_t k = 0; k < n; ++k) {
      const double e = std::exp(-q[2] * x[k]);
      const Eigen::Vector3d j(1.0, -e, q[1] * x[k] * e);
      const double r = y[k] - (q[0] - q[1] * e);
      h += d.w[k] * j * j.transpose();
      g += d.w[k] * j * r;
    }
  };
  double chi2 = best, lambda = 1e-3;
  bool converged = false;
  Eigen::Matrix3d h;
  Eigen::Vector3d g;
  for (int iter = 0; iter < 500 && !converged; ++iter) {
    normal_equations(p, h, g);
    bool accepted = false;
    while (lambda < 1e16) {
      Eigen::Matrix3d a = h;
      for (int i = 0; i < 3; ++i) a(i, i) += lambda * std::max(h(i, i), 1e-300);
      const Eigen::Vector3d step = a.ldlt().solve(g);
      const Params trial = p + step;
      const double c2 =
          trial.allFinite() ? chi2_of(d, trial) : std::numeric_limits<double>::infinity();
      if (c2 <= chi2) {
        const double drop = chi2 - c2;
        const bool small_step =
            step.cwiseAbs().maxCoeff() <= 1e-10 * (p.cwiseAbs().maxCoeff() + 1e-300);
        p = trial;
        lambda = std::max(lambda / 10, 1e-12);
        accepted = true;
        if (drop <= 1e-12 * chi2 + 1e-300 || small_step) converged = true;
        chi2 = c2;
        break;
      }
      lambda *= 10;
    }
    if (!accepted) {
      // No step lowers chi^2 any more: a minimum to machine precision.
      converged = true;
    }
  }
  out.a = p[0];
  out.b = p[1];
  out.c = p[2];
  out.chi2 = chi2;
  out.dof = static_cast<int>(n) - 3;
  if (!converged) {
    out.message = "Levenberg-Marquardt did not converge in 500 iterations";
    out.a_error = out.b_error = out.c_error = nan;
    return out;
  }
  normal_equations(p, h, g);
  Eigen::FullPivLU<Eigen::Matrix3d> lu(h);
  if (!lu.isInvertible() || !(lu.rcond() > 1e-14)) {
    out.message = "the data do not determine A, B and C separately (singular covariance)";
    out.a_error = out.b_error = out.c_error = nan;
    return out;
  }
  Eigen::Matrix3d cov = lu.inverse();
  if (!sigma_known) {
    if (out.dof > 0) {
      cov *= chi2 / out.dof;
    } else {
      cov.setConstant(nan);
      out.message = "3 points and no sigma: the errors cannot be estimated";
    }
  }
  out.converged = true;
  out.a_error = std::sqrt(cov(0, 0));
  out.b_error = std::sqrt(cov(1, 1));
  out.c_error = std::sqrt(cov(2, 2));
  if (out.c < 0 && out.message.empty()) {
    out.message = "C < 0: the data grow faster than a saturating exponential";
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
          {"message", f.message}};
}

}  // namespace shearcell::analysis
