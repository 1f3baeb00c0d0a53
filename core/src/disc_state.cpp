#include "shearcell/disc_state.h"

#include <numbers>

namespace shearcell {

void DiscState::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &angle, &omega, &fx, &fy, &torque, &contact_torque, &normal_sum,
                  &radius, &mass, &inertia, &inv_mass, &inv_inertia}) {
    v->resize(n, 0.0);
  }
  blocked.resize(n, 0);
  kind.resize(n, DiscKind::free);
  id.resize(n, 0);
}

std::size_t DiscState::add(double px, double py, double r, double density, DiscKind k) {
  const std::size_t i = size();
  resize(i + 1);
  x[i] = px;
  y[i] = py;
  radius[i] = r;
  mass[i] = density * std::numbers::pi * r * r;
  inertia[i] = 0.5 * mass[i] * r * r;
  // Wall discs are kinematic: they never respond to forces.
  inv_mass[i] = k == DiscKind::free ? 1.0 / mass[i] : 0.0;
  inv_inertia[i] = k == DiscKind::free ? 1.0 / inertia[i] : 0.0;
  kind[i] = k;
  id[i] = static_cast<std::int64_t>(i);
  return i;
}

}  // namespace shearcell
