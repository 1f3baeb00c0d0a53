// The tangential law: a Luding spring on the relative velocity of the contact point,
//   v_t = (v_i - v_j) . t - (a_i omega_i + a_j omega_j),   a = R - h/2,
// its force f_t t on i, its torques -a_i f_t on i and -a_j f_t on j.
// Contact time: the half period of the lightest pair, pi sqrt(m_t / (k_t R_ij)) with
// 1/m_t = sum (1/m + R^2/J) = 3/m_ij; its damping rate 3 gamma_t (with the spin).
#pragma once

#include <cmath>
#include <numbers>

#include "laws/luding_spring.h"

namespace shearcell::laws {

struct NoTangential {
  static constexpr bool enabled = false;
};

struct Tangential : LudingSpring {
  static constexpr bool enabled = true;
  static constexpr const char* name = "tangential";

  static Tangential from(const SpringLaw& block) { return {LudingSpring::from(block)}; }

  static double half_period(const SpringLaw& block, double m_ij, double r_ij) {
    return std::numbers::pi * std::sqrt((m_ij / 3) / (block.stiffness * r_ij));
  }
  static double damping_rate(const SpringLaw& block) { return 3 * block.damping; }
};

}  // namespace shearcell::laws
