// Contact laws as compile-time policies (physics.md "Normal force", "Tangential force",
// "Rolling resistance"). A force pass is instantiated once per combination, so a scene
// pays only for the laws it names: an absent law is an empty policy the compiler removes.
//
// Conventions: n points from j to i, t = z x n = (-n_y, n_x); springs are signed scalars
// along t, which keeps them tangential with their length under rigid rotation (the
// projection-and-rescale of physics.md, exact by construction in 2D).
#pragma once

#include <cmath>

#include "shearcell/scene.h"

namespace shearcell::laws {

/// Hertz: f_n = k_n sqrt(R_ij) h^{3/2} - gamma_n m_ij v_n, clamped at 0 (no tension).
struct HertzNormal {
  double k = 0, gamma = 0;
  double elastic(double h, double r_ij) const { return k * std::sqrt(r_ij * h) * h; }
  double magnitude(double h, double r_ij, double m_ij, double v_n) const {
    const double f = elastic(h, r_ij) - gamma * m_ij * v_n;
    return f > 0 ? f : 0.0;
  }
  /// U = (2/5) k sqrt(R_ij) h^{5/2}
  double energy(double h, double r_ij) const { return 0.4 * elastic(h, r_ij) * h; }
};

/// Hooke: f_n = k_n h - gamma_n m_ij v_n, clamped at 0.
struct LinearNormal {
  double k = 0, gamma = 0;
  double elastic(double h, double /*r_ij*/) const { return k * h; }
  double magnitude(double h, double r_ij, double m_ij, double v_n) const {
    const double f = elastic(h, r_ij) - gamma * m_ij * v_n;
    return f > 0 ? f : 0.0;
  }
  double energy(double h, double /*r_ij*/) const { return 0.5 * k * h * h; }
};

/// Energy the normal law dissipated over dt: (f_elastic - f_n) v_n dt, i.e. the damping
/// gamma m v_n^2 dt, or the elastic force itself where the no-tension clamp acts.
template <class Normal>
double normal_dissipation(const Normal& law, double f_n, double h, double r_ij, double m_ij,
                          double v_n, double dt) {
  const double lost = f_n > 0 ? law.gamma * m_ij * v_n : law.elastic(h, r_ij);
  return lost * v_n * dt;
}

/// Luding's spring with static and dynamic Coulomb limits (physics.md steps 2-4),
/// shared by the tangential and the rolling law: only the velocity and the lever differ.
/// Returns the force along t and advances the spring; `sliding` is set on the kinetic branch,
/// `dissipated` receives the energy the damping and a slip took out of it over dt.
///
/// The spring is advanced by v dt before the trial force (as LAMMPS does), so the force is
/// that of the current positions: a force from the spring of the previous step lags one
/// step behind them, which pumps energy into an undamped spring at the rate omega^2 dt / 2
/// (10% per half period at dt = 0.02 of it) and kept stiff-spring packings from settling.
struct LudingSpring {
  double k = 0, gamma = 0, mu_s = 0, mu_d = 0;
  double force(double& xi, double v, double r_ij, double m_ij, double f_n, double dt, bool& sliding,
               double& dissipated) const {
    const double kr = k * r_ij;
    const double damping = gamma * m_ij * v;
    const double loaded = xi + v * dt;
    const double trial = -kr * loaded - damping;
    if (std::abs(trial) <= mu_s * f_n) {
      xi = loaded;
      sliding = false;
      dissipated = damping * v * dt;
      return trial;
    }
    // Kinetic: the force sits on the dynamic limit and the spring is reset so that the
    // trial force of this very state reproduces it (the 1/(k R_ij) erratum of physics.md).
    // What the bodies did on the contact and the spring no longer holds is dissipated.
    const double f = std::copysign(mu_d * f_n, trial);
    const double previous = xi;
    xi = -(f + damping) / kr;
    dissipated = -f * v * dt - 0.5 * kr * (xi * xi - previous * previous);
    sliding = true;
    return f;
  }
  double energy(double xi, double r_ij) const { return 0.5 * k * r_ij * xi * xi; }
};

struct NoTangential {
  static constexpr bool enabled = false;
};
struct Tangential : LudingSpring {
  static constexpr bool enabled = true;
};
struct NoRolling {
  static constexpr bool enabled = false;
};
struct Rolling : LudingSpring {
  static constexpr bool enabled = true;
};

}  // namespace shearcell::laws
