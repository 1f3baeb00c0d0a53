#include "packing_generator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

namespace shearcell {

double draw_radius(const RadiusSpec& spec, RandomStream& random) {
  const double z = random.uniform();
  switch (spec.distribution) {
    case RadiusDistribution::uniform_mass:
      return spec.min * spec.max / (spec.max - z * (spec.max - spec.min));
    case RadiusDistribution::uniform_radius:
      return spec.min + z * (spec.max - spec.min);
    case RadiusDistribution::monodisperse:
      return spec.min;
  }
  return spec.min;
}

namespace {

/// Random sequential addition in [x0, x0 + w) x [y0, y0 + h), periodic in x (and in y when
/// periodic_y), largest discs first so that they find room. Returns false when a disc
/// finds no room in its attempts.
bool place_without_overlap(const std::vector<double>& radii, double w, double y0, double h,
                           bool periodic_y, RandomStream& random, std::vector<double>& px,
                           std::vector<double>& py, std::size_t& failed) {
  const std::size_t n = radii.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });
  const double r_max = n ? radii[order[0]] : 1.0;
  const double cell = 2 * r_max;
  const int nx = std::max(1, static_cast<int>(w / cell));
  const int ny = std::max(1, static_cast<int>(h / cell));
  const double cw = w / nx, ch = h / ny;
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(nx * ny));
  px.assign(n, 0);
  py.assign(n, 0);
  constexpr int kAttempts = 20000;
  for (const std::size_t i : order) {
    const double r = radii[i];
    bool placed = false;
    for (int attempt = 0; attempt < kAttempts && !placed; ++attempt) {
      const double x = random.uniform() * w;
      const double y = periodic_y ? y0 + random.uniform() * h
                                  : y0 + r + random.uniform() * std::max(0.0, h - 2 * r);
      const int cx = std::min(nx - 1, static_cast<int>(x / cw));
      const int cy = std::min(ny - 1, static_cast<int>((y - y0) / ch));
      bool overlaps = false;
      for (int dy = -1; dy <= 1 && !overlaps; ++dy) {
        int row = cy + dy;
        if (row < 0 || row >= ny) {
          if (!periodic_y) continue;
          row = (row + ny) % ny;
        }
        for (int dx = -1; dx <= 1 && !overlaps; ++dx) {
          const int col = ((cx + dx) % nx + nx) % nx;
          const int neighbour = row * nx + col;
          for (const std::size_t j : grid[static_cast<std::size_t>(neighbour)]) {
            double ddx = x - px[j], ddy = y - py[j];
            ddx -= w * std::nearbyint(ddx / w);
            if (periodic_y) ddy -= h * std::nearbyint(ddy / h);
            const double reach = r + radii[j];
            if (ddx * ddx + ddy * ddy < reach * reach) {
              overlaps = true;
              break;
            }
          }
        }
      }
      if (!overlaps) {
        px[i] = x;
        py[i] = y;
        const int own = cy * nx + cx;
        grid[static_cast<std::size_t>(own)].push_back(i);
        placed = true;
      }
    }
    if (!placed) {
      failed = i;
      return false;
    }
  }
  return true;
}

Failure placement_failure(std::size_t disc) {
  return Failure{
      "invalid_scene",
      "could not place disc " + std::to_string(disc) + " without overlap in the dilute start",
      std::nullopt, static_cast<std::int64_t>(disc), "lower particles.initial_solid_fraction"};
}

}  // namespace

namespace {

/// Radii drawn from the grains' distribution for a row of touching discs at least `length`
/// long (and of at least 4 discs).
std::vector<double> touching_row(const RadiusSpec& spec, double length, RandomStream& random) {
  std::vector<double> radii;
  double sum = 0;
  while (radii.size() < 4 || 2 * sum < length) {
    radii.push_back(draw_radius(spec, random));
    sum += radii.back();
  }
  return radii;
}

}  // namespace

GeneratedPacking generate_packing(const Scene& scene, RandomStream& random) {
  GeneratedPacking out;
  const auto& parts = scene.particles;
  const auto& boundary = scene.boundary;
  const double density = parts.density;

  if (parts.listed()) {
    for (const auto& disc : parts.discs) {
      const auto i =
          out.discs.add(disc.position[0], disc.position[1], disc.radius, density, DiscKind::free);
      out.discs.vx[i] = disc.velocity[0];
      out.discs.vy[i] = disc.velocity[1];
      out.discs.omega[i] = disc.angular_velocity;
    }
    const Vec2 box = boundary.box.value_or(Vec2{0, 0});
    out.cell.lx = box[0];
    out.cell.ly = box[1];
    return out;
  }

  std::vector<double> radii(static_cast<std::size_t>(parts.count));
  for (auto& r : radii) r = draw_radius(parts.radius, random);
  const double area = std::accumulate(radii.begin(), radii.end(), 0.0, [](double s, double r) {
    return s + std::numbers::pi * r * r;
  });
  const double nu0 = parts.initial_solid_fraction;
  std::vector<double> px, py;
  std::size_t failed = 0;

  const double mean_r = std::accumulate(radii.begin(), radii.end(), 0.0) / double(radii.size());

  if (boundary.type == BoundaryType::walls) {
    const double lx_target = std::sqrt(area / (kWallsDesignSolidFraction * boundary.aspect_ratio));
    std::vector<double> bottom_radii, top_radii;
    if (boundary.wall_discs == WallDiscs::polydisperse) {
      bottom_radii = touching_row(parts.radius, lx_target, random);
      top_radii = touching_row(parts.radius, lx_target, random);
      // Both rows close over the same period: the top row is scaled to the bottom's length.
      const double scale = std::accumulate(bottom_radii.begin(), bottom_radii.end(), 0.0) /
                           std::accumulate(top_radii.begin(), top_radii.end(), 0.0);
      for (double& r : top_radii) r *= scale;
    } else {
      const double r = boundary.wall_disc_radius.value_or(mean_r);
      const auto count = static_cast<std::size_t>(std::max(4L, std::lround(lx_target / (2 * r))));
      bottom_radii.assign(count, r);
      top_radii.assign(count, r);
    }
    const double lx = 2 * std::accumulate(bottom_radii.begin(), bottom_radii.end(), 0.0);
    const double rw = std::max(*std::max_element(bottom_radii.begin(), bottom_radii.end()),
                               *std::max_element(top_radii.begin(), top_radii.end()));
    const double gap = area / (nu0 * lx);  // free height between the wall discs' surfaces
    out.cell.lx = lx;
    out.cell.bottom_y = 0;
    out.cell.top_y = gap + 2 * rw;
    if (!place_without_overlap(radii, lx, rw, gap, false, random, px, py, failed)) {
      out.failure = placement_failure(failed);
      return out;
    }
    for (std::size_t i = 0; i < radii.size(); ++i)
      out.discs.add(px[i], py[i], radii[i], density, DiscKind::free);
    out.discs.renumber_along_z_curve(radii.size(), 2 * mean_r, rw);
    double top_mass = 0, x = 0;
    for (const double r : bottom_radii) {
      out.discs.add(x + r, out.cell.bottom_y, r, density, DiscKind::bottom_wall);
      x += 2 * r;
    }
    x = 0;
    for (const double r : top_radii) {
      const auto i = out.discs.add(x + r, out.cell.top_y, r, density, DiscKind::top_wall);
      top_mass += out.discs.mass[i];
      x += 2 * r;
    }
    out.cell.top_mass = boundary.wall_mass.value_or(top_mass);
    return out;
  }

  // periodic and lees_edwards: a dilute periodic cell, L_y = aspect_ratio L_x.
  const double lx = std::sqrt(area / (nu0 * boundary.aspect_ratio));
  const double ly = boundary.aspect_ratio * lx;
  out.cell.lx = lx;
  out.cell.ly = ly;
  if (!place_without_overlap(radii, lx, 0, ly, true, random, px, py, failed)) {
    out.failure = placement_failure(failed);
    return out;
  }
  for (std::size_t i = 0; i < radii.size(); ++i)
    out.discs.add(px[i], py[i], radii[i], density, DiscKind::free);
  // Drawn at random in space; numbered along a Z-curve, a 65536-disc packing ran 17% faster
  // on one thread and a 16384-disc one 1.75x on two (0.77x before), 2026-12-23.
  out.discs.renumber_along_z_curve(radii.size(), 2 * mean_r, 0);
  return out;
}

}  // namespace shearcell
