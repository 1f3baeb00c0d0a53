// Luding's spring with static and dynamic Coulomb limits (physics.md "Tangential force",
// steps 2-4), shared by the tangential and the rolling law: only the velocity and the lever
// differ. Springs are signed scalars along t = z x n, which keeps them tangential with their
// length under rigid rotation (the projection-and-rescale of physics.md, exact in 2D).
//   trial f = -k R_ij (xi + v dt) - gamma m_ij v
//   static  while |trial| <= mu_s f_n: xi += v dt, f = trial
//   kinetic otherwise: f = sign(trial) mu_d f_n and xi reset so that the trial force of this
//           state reproduces f (the 1/(k R_ij) erratum of physics.md)
//   U = k R_ij xi^2 / 2
#pragma once

#include <cmath>

#include "shearcell/scene.h"
#include "shearcell/scene_rules.h"

namespace shearcell::laws {

struct LudingSpring {
  double k = 0, gamma = 0, mu_s = 0, mu_d = 0;

  static LudingSpring from(const SpringLaw& block) {
    return {block.stiffness, block.damping, block.mu_static, dynamic_friction(block)};
  }

  /// Returns the force along t and advances the spring; `sliding` is set on the kinetic
  /// branch, `dissipated` receives the energy the damping and a slip took out of it over dt.
  ///
  /// The spring is advanced by v dt before the trial force (as LAMMPS does), so the force is
  /// that of the current positions: a force from the spring of the previous step lags one
  /// step behind them, which pumps energy into an undamped spring at the rate omega^2 dt / 2
  /// (10% per half period at dt = 0.02 of it) and kept stiff-spring packings from settling.
  [[gnu::always_inline]] double force(double& xi, double v, double r_ij, double m_ij, double f_n,
                                      double dt, bool& sliding, double& dissipated) const {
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

}  // namespace shearcell::laws
