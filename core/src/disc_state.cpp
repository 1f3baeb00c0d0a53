#include "shearcell/disc_state.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace shearcell {

namespace {

/// Spreads the low 32 bits of v to the even bits of the result (a Morton code's half).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0xffffffffULL;
  v = (v | (v << 16)) & 0x0000ffff0000ffffULL;
  v = (v | (v << 8)) & 0x00ff00ff00ff00ffULL;
  v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | (v << 2)) & 0x3333333333333333ULL;
  v = (v | (v << 1)) & 0x5555555555555555ULL;
  return v;
}

/// v[k] = old v[order[k]] for k < order.size(); the rest (and an empty v) as they were.
template <class T>
void permute_front(std::vector<T>& v, const std::vector<std::size_t>& order) {
  if (v.size() < order.size()) return;
  std::vector<T> front(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) front[k] = v[order[k]];
  std::copy(front.begin(), front.end(), v.begin());
}

}  // namespace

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

void DiscState::renumber_along_z_curve(std::size_t count, double cell, double y0) {
  count = std::min(count, size());
  std::vector<std::uint64_t> key(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto cx = static_cast<std::uint64_t>(std::max(0.0, std::floor(x[i] / cell)));
    const auto cy = static_cast<std::uint64_t>(std::max(0.0, std::floor((y[i] - y0) / cell)));
    key[i] = spread_bits(cx) | (spread_bits(cy) << 1);
  }
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  for (auto* v : {&x, &y, &vx, &vy, &angle, &omega, &fx, &fy, &torque, &contact_torque, &normal_sum,
                  &normal_vector_x, &normal_vector_y, &rolling_torque, &radius, &mass, &inertia,
                  &inv_mass, &inv_inertia})
    permute_front(*v, order);
  permute_front(blocked, order);
  permute_front(kind, order);
  for (std::size_t k = 0; k < count; ++k) id[k] = static_cast<std::int64_t>(k);
}

}  // namespace shearcell
