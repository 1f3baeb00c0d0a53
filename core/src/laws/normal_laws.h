// The table of normal laws a scene may name. The force pass, the contact-time estimate,
// the elastic energy and the law's name are all chosen from this list, once per stage:
// each law's loop is its own instantiation (no per-pair dispatch).
// A normal law gives: model, name, stiffness_needs_overlap, from(NormalLaw), the members
// k and gamma, elastic(h, R_ij), energy(h, R_ij), overlap_of_force(F, R_ij) and
// stiffness_at(h, R_ij) (see linear_normal.h).
// A new normal law: its header in this folder, its type in NormalLaws below, its
// enumerator in NormalModel (scene.h); docs/architecture.md walks through it.
#pragma once

#include <tuple>
#include <vector>

#include "laws/hertz_normal.h"
#include "laws/linear_normal.h"
#include "shearcell/scene.h"

namespace shearcell::laws {

template <class... Laws>
struct NormalLawList {
  /// Calls f(Law{}) for the law registered for `model` and returns its result; a value-
  /// initialised result (nullptr, 0) when no law is registered for it.
  template <class F>
  static auto visit(NormalModel model, F&& f) {
    using First = std::tuple_element_t<0, std::tuple<Laws...>>;
    decltype(f(First{})) out{};
    static_cast<void>(((Laws::model == model ? (out = f(Laws{}), true) : false) || ...));
    return out;
  }
  /// The registered models, in the table's order.
  static std::vector<NormalModel> models() { return {Laws::model...}; }
};

using NormalLaws = NormalLawList<HertzNormal, LinearNormal>;

/// f_n = f_elastic(h) - gamma m_ij v_n, clamped at 0 (no tension): the damping every
/// normal law shares.
template <class Normal>
double normal_force(const Normal& law, double h, double r_ij, double m_ij, double v_n) {
  const double f = law.elastic(h, r_ij) - law.gamma * m_ij * v_n;
  return f > 0 ? f : 0.0;
}

/// Energy a normal law dissipated over dt: (f_elastic - f_n) v_n dt, i.e. the damping
/// gamma m v_n^2 dt, or the elastic force itself where the no-tension clamp acts.
template <class Normal>
double normal_dissipation(const Normal& law, double f_n, double h, double r_ij, double m_ij,
                          double v_n, double dt) {
  const double lost = f_n > 0 ? law.gamma * m_ij * v_n : law.elastic(h, r_ij);
  return lost * v_n * dt;
}

}  // namespace shearcell::laws
