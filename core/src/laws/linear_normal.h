// The linear (Hooke) normal law (physics.md "Normal force"):
//   f_n = k_n h - gamma_n m_ij v_n, clamped at 0 (no tension),   U = k_n h^2 / 2.
// Its stiffness is k_n at every overlap, so its contact time needs no h*.
#pragma once

#include "shearcell/scene.h"

namespace shearcell::laws {

struct LinearNormal {
  static constexpr NormalModel model = NormalModel::linear;
  static constexpr const char* name = "linear";
  static constexpr bool stiffness_needs_overlap = false;

  double k = 0, gamma = 0;  ///< k_n, gamma_n (mass-scaled)

  static LinearNormal from(const NormalLaw& block) { return {block.stiffness, block.damping}; }

  double elastic(double h, double /*r_ij*/) const { return k * h; }
  double energy(double h, double /*r_ij*/) const { return 0.5 * k * h * h; }

  double overlap_of_force(double force, double /*r_ij*/) const { return force / k; }
  double stiffness_at(double /*h*/, double /*r_ij*/) const { return k; }
};

}  // namespace shearcell::laws
