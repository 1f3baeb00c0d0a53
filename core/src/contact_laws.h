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
  double magnitude(double h, double r_ij, double m_ij, double v_n) const {
    const double f = k * std::sqrt(r_ij * h) * h - gamma * m_ij * v_n;
    return f > 0 ? f : 0.0;
  }
};

/// Hooke: f_n = k_n h - gamma_n m_ij v_n, clamped at 0.
struct LinearNormal {
  double k = 0, gamma = 0;
  double magnitude(double h, double /*r_ij*/, double m_ij, double v_n) const {
    const double f = k * h - gamma * m_ij * v_n;
    return f > 0 ? f : 0.0;
  }
};

/// Luding's spring with static and dynamic Coulomb limits (physics.md steps 2-4),
/// shared by the tangential and the rolling law: only the velocity and the lever differ.
/// Returns the force along t and advances the spring; `sliding` is set on the kinetic branch.
struct LudingSpring {
  double k = 0, gamma = 0, mu_s = 0, mu_d = 0;
  double force(double& xi, double v, double r_ij, double m_ij, double f_n, double dt,
               bool& sliding) const {
    const double kr = k * r_ij;
    const double damping = gamma * m_ij * v;
    const double trial = -kr * xi - damping;
    if (std::abs(trial) <= mu_s * f_n) {
      xi += v * dt;
      sliding = false;
      return trial;
    }
    // Kinetic: the force sits on the dynamic limit and the spring is reset so that the
    // trial force of this very state reproduces it (the 1/(k R_ij) erratum of physics.md).
    const double f = std::copysign(mu_d * f_n, trial);
    xi = -(f + damping) / kr;
    sliding = true;
    return f;
  }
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
