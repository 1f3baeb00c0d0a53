// The Hertz normal law (physics.md "Normal force"):
//   f_n = k_n sqrt(R_ij) h^{3/2} - gamma_n m_ij v_n, clamped at 0 (no tension),
//   U = (2/5) k_n sqrt(R_ij) h^{5/2}.
// Its stiffness grows with the overlap, so its contact time needs a characteristic overlap h*.
#pragma once

#include <cmath>

#include "shearcell/scene.h"

namespace shearcell::laws {

struct HertzNormal {
  static constexpr NormalModel model = NormalModel::hertz;
  static constexpr const char* name = "hertz";
  /// The contact time depends on the overlap: the scene must give h* or a force scale.
  static constexpr bool stiffness_needs_overlap = true;

  double k = 0, gamma = 0;  ///< k_n, gamma_n (mass-scaled)

  static HertzNormal from(const NormalLaw& block) { return {block.stiffness, block.damping}; }

  double elastic(double h, double r_ij) const { return k * std::sqrt(r_ij * h) * h; }
  double energy(double h, double r_ij) const { return 0.4 * elastic(h, r_ij) * h; }

  /// h* of a load F: k_n sqrt(R_ij) h*^{3/2} = F.
  double overlap_of_force(double force, double r_ij) const {
    return std::pow(force / (k * std::sqrt(r_ij)), 2.0 / 3.0);
  }
  /// df/dh at the overlap h: the spring constant of the contact-time estimate.
  double stiffness_at(double h, double r_ij) const { return 1.5 * k * std::sqrt(r_ij * h); }
};

}  // namespace shearcell::laws
