#include "measurement.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shearcell {

double cell_volume(const CellState& cell, BoundaryType boundary) {
  return boundary == BoundaryType::walls ? cell.lx * (cell.top_y - cell.bottom_y)
                                         : cell.lx * cell.ly;
}

namespace {

/// Area of the disc (centre height yc, radius r) below the line y = c.
double disc_area_below(double yc, double r, double c) {
  const double u = std::clamp((c - yc) / r, -1.0, 1.0);
  return r * r * (std::numbers::pi - std::acos(u) + u * std::sqrt(1 - u * u));
}

}  // namespace

double bulk_band_margin(double wall_disc_radius, double mean_diameter) {
  return wall_disc_radius + 2 * mean_diameter;
}

double coordination_without_rattlers(const DiscState& discs,
                                     const std::vector<ContactEnds>& contacts) {
  const std::size_t n = discs.size();
  // Contacts of each disc (CSR, 32-bit: a million discs' graph in 25 MB), so that
  // removing a rattler visits only its own contacts.
  std::vector<std::uint32_t> start(n + 1, 0);
  for (const auto& c : contacts) {
    ++start[static_cast<std::size_t>(c.i) + 1];
    ++start[static_cast<std::size_t>(c.j) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<std::int32_t> partner(start[n]);
  // Filled with start[i] as disc i's cursor, which leaves it at start[i + 1]; shifted back.
  for (const auto& c : contacts) {
    partner[start[static_cast<std::size_t>(c.i)]++] = c.j;
    partner[start[static_cast<std::size_t>(c.j)]++] = c.i;
  }
  for (std::size_t i = n; i > 0; --i) start[i] = start[i - 1];
  start[0] = 0;
  std::vector<std::int32_t> degree(n);
  std::vector<std::uint8_t> removed(n, 0);
  std::vector<std::size_t> pending;  // free discs with fewer than 2 contacts
  for (std::size_t i = 0; i < n; ++i) {
    degree[i] = static_cast<std::int32_t>(start[i + 1] - start[i]);
    if (discs.kind[i] == DiscKind::free && degree[i] < 2) {
      removed[i] = 1;
      pending.push_back(i);
    }
  }
  while (!pending.empty()) {
    const std::size_t i = pending.back();
    pending.pop_back();
    for (std::size_t s = start[i]; s < start[i + 1]; ++s) {
      const auto j = static_cast<std::size_t>(partner[s]);
      if (removed[j]) continue;
      if (--degree[j] < 2 && discs.kind[j] == DiscKind::free) {
        removed[j] = 1;
        pending.push_back(j);
      }
    }
  }
  double ends = 0, kept = 0;
  for (const auto& c : contacts) {
    const auto a = static_cast<std::size_t>(c.i), b = static_cast<std::size_t>(c.j);
    if (removed[a] || removed[b]) continue;
    ends += (discs.kind[a] == DiscKind::free) + (discs.kind[b] == DiscKind::free);
  }
  for (std::size_t i = 0; i < n; ++i) kept += discs.kind[i] == DiscKind::free && !removed[i];
  return kept > 0 ? ends / kept : 0.0;
}

ObservableRecord measure_observables(const DiscState& d, const CellState& cell,
                                     const PassTally& tally, const MeasureContext& ctx) {
  ObservableRecord r;
  const double volume = cell_volume(cell, ctx.boundary);
  double kinetic[2][2] = {{0, 0}, {0, 0}};
  double free_area = 0, translational = 0, rotational = 0, diameter_sum = 0, spin_sum = 0;
  double wall_radius = 0;
  std::int64_t n_free = 0, blocked = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.kind[i] != DiscKind::free) {
      wall_radius = std::max(wall_radius, d.radius[i]);
      continue;
    }
    ++n_free;
    const double ux = d.vx[i] - streaming_velocity(cell, ctx.boundary, d.y[i]);
    const double uy = d.vy[i];
    kinetic[0][0] += d.mass[i] * ux * ux;
    kinetic[0][1] += d.mass[i] * ux * uy;
    kinetic[1][1] += d.mass[i] * uy * uy;
    translational += 0.5 * d.mass[i] * (ux * ux + uy * uy);
    rotational += 0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
    spin_sum += std::abs(d.omega[i]);
    free_area += std::numbers::pi * d.radius[i] * d.radius[i];
    diameter_sum += 2 * d.radius[i];
    blocked += d.blocked[i];
  }
  kinetic[1][0] = kinetic[0][1];
  for (std::size_t a = 0; a < 2; ++a)
    for (std::size_t b = 0; b < 2; ++b) {
      r.stress[a][b] = tally.virial[a][b] / volume;
      r.stress_kinetic[a][b] = kinetic[a][b] / volume;
    }
  // p and q from the symmetric part of the total stress (compressive positive).
  const double sxx = r.stress[0][0] + r.stress_kinetic[0][0];
  const double syy = r.stress[1][1] + r.stress_kinetic[1][1];
  const double sxy = 0.5 * (r.stress[0][1] + r.stress[1][0]) + r.stress_kinetic[0][1];
  const double centre = 0.5 * (sxx + syy);
  const double radius = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  r.p = centre;
  r.q = radius;
  r.q_over_p = centre > 0 ? radius / centre : 0.0;
  // mu* from the bulk is sigma_xy / sigma_yy with sigma_xy = (1/V) sum f_x d_y: the
  // component that balances the wall traction (physics.md). Forward shear (top moving +x)
  // makes it negative in the compressive-positive convention; mu* is reported positive
  // for it, like the wall's resistance.
  const double sxy_total = r.stress[0][1] + r.stress_kinetic[0][1];
  r.mu_star_bulk = syy > 0 ? -sxy_total / syy : 0.0;
  // sigma_xy - sigma_yx = (1/V) sum_i T_i: nonzero where discs keep torques (walls, mu_c).
  r.stress_antisymmetric = 0.5 * (r.stress[0][1] - r.stress[1][0]);
  if (ctx.boundary == BoundaryType::walls) {
    r.mu_star = cell.wall_fy > 0 ? -cell.wall_fx / cell.wall_fy : 0.0;
    r.wall_gap = cell.top_y - cell.bottom_y;
  } else {
    r.mu_star = r.mu_star_bulk;
    r.wall_gap = cell.ly;
  }
  if (tally.free_free > 0) {
    for (std::size_t a = 0; a < 2; ++a)
      for (std::size_t b = 0; b < 2; ++b)
        r.fabric[a][b] = tally.fabric[a][b] / double(tally.free_free);
    const double fc = 0.5 * (r.fabric[0][0] + r.fabric[1][1]);
    const double fr =
        std::sqrt(0.25 * (r.fabric[0][0] - r.fabric[1][1]) * (r.fabric[0][0] - r.fabric[1][1]) +
                  r.fabric[0][1] * r.fabric[0][1]);
    r.anisotropy = 2 * (2 * fr);  // a = 2 (F1 - F2), F1 - F2 = 2 fr
    double angle = 0.5 * std::atan2(2 * r.fabric[0][1], r.fabric[0][0] - r.fabric[1][1]);
    if (angle < 0) angle += std::numbers::pi;
    r.anisotropy_angle = fc > 0 ? angle : 0.0;
  }
  const double nf = n_free > 0 ? double(n_free) : 1.0;
  r.coordination = double(2 * tally.free_free + tally.free_wall) / nf;
  r.coordination_free = double(2 * tally.free_free) / nf;
  r.coordination_no_rattlers = coordination_without_rattlers(d, tally.contacts);
  r.solid_fraction = free_area / volume;
  r.solid_fraction_bulk = r.solid_fraction;
  if (ctx.boundary == BoundaryType::walls) {
    // Grains only, in a band clear of the wall layers, so walls and Lees-Edwards compare.
    const double margin = bulk_band_margin(
        wall_radius, n_free > 0 ? diameter_sum / double(n_free) : ctx.mean_diameter);
    const double low = cell.bottom_y + margin, high = cell.top_y - margin;
    if (high > low) {
      double inside = 0;
      for (std::size_t i = 0; i < d.size(); ++i) {
        if (d.kind[i] != DiscKind::free) continue;
        inside +=
            disc_area_below(d.y[i], d.radius[i], high) - disc_area_below(d.y[i], d.radius[i], low);
      }
      r.solid_fraction_bulk = inside / (cell.lx * (high - low));
    }
  }
  r.void_ratio = r.solid_fraction > 0 ? 1 / r.solid_fraction - 1 : 0.0;
  const double shear_rate = ctx.boundary == BoundaryType::walls && r.wall_gap > 0
                                ? cell.top_vx / r.wall_gap
                                : cell.shear_rate;
  const double mean_diameter = n_free > 0 ? diameter_sum / nf : ctx.mean_diameter;
  const double pressure = ctx.confining_pressure > 0 ? ctx.confining_pressure : r.p;
  r.inertial_number =
      pressure > 0 ? mean_diameter * std::abs(shear_rate) * std::sqrt(ctx.density / pressure) : 0;
  r.kinetic_energy = translational;
  r.rotational_energy = rotational;
  r.mean_abs_omega = spin_sum / nf;
  r.blocked_fraction = double(blocked) / nf;
  const auto contacts = tally.free_free + tally.free_wall;
  r.max_overlap = tally.max_overlap_ratio;
  if (contacts > 0) {
    r.mean_overlap = tally.overlap_sum / double(contacts);
    r.large_overlap_fraction = double(tally.large_overlaps) / double(contacts);
  }
  r.sliding_fraction =
      ctx.has_tangential && contacts > 0 ? double(tally.sliding) / double(contacts) : 0.0;
  if (ctx.confining_pressure > 0) {
    const double held = ctx.boundary == BoundaryType::walls ? cell.wall_fy / cell.lx : syy;
    r.pressure_error = (held - ctx.confining_pressure) / ctx.confining_pressure;
  }
  return r;
}

}  // namespace shearcell
