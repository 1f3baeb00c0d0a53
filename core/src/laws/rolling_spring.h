// The rolling law: a Luding spring on the rolling velocity v_r = R_ij (omega_i - omega_j),
// its torque tau = R_ij f_r on i and -tau on j (no force).
// Contact time: the half period of the lightest pair, pi sqrt(J_ij / (k_r R_ij^3)) with
// J_ij = (1/J_i + 1/J_j)^-1; its damping rate gamma_r m_ij R_ij^2 / J_ij (= gamma_r / 2).
#pragma once

#include <cmath>
#include <numbers>

#include "laws/luding_spring.h"

namespace shearcell::laws {

struct NoRolling {
  static constexpr bool enabled = false;
};

struct Rolling : LudingSpring {
  static constexpr bool enabled = true;
  static constexpr const char* name = "rolling";

  static Rolling from(const SpringLaw& block) { return {LudingSpring::from(block)}; }

  static double half_period(const SpringLaw& block, double j_ij, double r_ij) {
    return std::numbers::pi * std::sqrt(j_ij / (block.stiffness * r_ij * r_ij * r_ij));
  }
  static double damping_rate(const SpringLaw& block, double m_ij, double r_ij, double j_ij) {
    return block.damping * m_ij * r_ij * r_ij / j_ij;
  }
};

}  // namespace shearcell::laws
