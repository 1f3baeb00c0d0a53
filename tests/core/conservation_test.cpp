// Conservation laws the integrator and the force pass must respect (physics.md).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

using testing::FrameProbe;
using testing::listed_scene;

/// n x n discs on a grid of the given spacing, random radii and velocities (fixed seed).
std::vector<ListedDisc> grid_gas(int n, double spacing, double r_lo, double r_hi, double speed,
                                 unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> radius(r_lo, r_hi), v(-speed, speed), w(-1, 1);
  std::vector<ListedDisc> discs;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      discs.push_back(
          {{(a + 0.5) * spacing, (b + 0.5) * spacing}, radius(rng), {v(rng), v(rng)}, w(rng)});
  return discs;
}

/// Kinetic plus elastic (Hertz) energy, by brute force over pairs with minimum image.
double total_energy(const DiscState& d, double box, double k_n) {
  double e = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    e += 0.5 * d.mass[i] * (d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i]) +
         0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
  for (std::size_t i = 0; i < d.size(); ++i)
    for (std::size_t j = i + 1; j < d.size(); ++j) {
      double dx = d.x[i] - d.x[j], dy = d.y[i] - d.y[j];
      dx -= box * std::nearbyint(dx / box);
      dy -= box * std::nearbyint(dy / box);
      const double h = d.radius[i] + d.radius[j] - std::hypot(dx, dy);
      if (h > 0) {
        const double r_ij = d.radius[i] * d.radius[j] / (d.radius[i] + d.radius[j]);
        e += 0.4 * k_n * std::sqrt(r_ij) * std::pow(h, 2.5);
      }
    }
  return e;
}

TEST(Conservation, UndampedFrictionlessGasKeepsItsEnergyOver1e5Steps) {
  const double k_n = 1e4, box = 20;
  auto discs = grid_gas(10, 2.0, 0.4, 0.6, 1.0, 7);
  Scene scene = listed_scene(discs, {box, box}, testing::hertz(k_n), 0, 100000, false);
  scene.integration.dt.reset();
  scene.integration.dt_fraction = 0.02;  // from the fastest initial impact
  scene.output.frames_every = Interval{IntervalUnit::steps, 5000};
  Simulation sim(scene);
  ASSERT_FALSE(sim.setup_failure());
  std::vector<double> energies;
  FrameProbe probe([&](const Frame& f) { energies.push_back(total_energy(f.discs, box, k_n)); });
  CancelToken cancel;
  ASSERT_EQ(sim.run(probe, cancel).status, RunStatus::succeeded);
  ASSERT_GE(energies.size(), 20u);
  double worst = 0;
  for (double e : energies) worst = std::max(worst, std::abs(e - energies.front()));
  EXPECT_LT(worst / energies.front(), 1e-3) << "over " << energies.size() << " frames";
  // It is a gas with collisions, not a set of free flyers.
  EXPECT_NE(sim.discs().vx[0], discs[0].velocity[0]);
}

TEST(Conservation, AngularMomentumOfAnIsolatedPairWithoutThreshold) {
  ContactModel model = testing::hertz(1e5, 20);
  model.tangential = testing::spring(2e4, 10, 0.4, 0.32);
  model.rolling = testing::spring(5e3, 5, 0.1, 0.08);
  std::vector<ListedDisc> discs = {{{10.3, 10.2}, 0.5, {-1.0, 0.1}, 3.0},
                                   {{9.2, 9.9}, 0.3, {0.8, 0.1}, -2.0}};
  Scene scene = listed_scene(discs, {20, 20}, model, 1e-4, 6000);
  Simulation sim(scene);
  auto angular_momentum = [](const DiscState& d) {
    double l = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
      l += d.mass[i] * (d.x[i] * d.vy[i] - d.y[i] * d.vx[i]) + d.inertia[i] * d.omega[i];
    return l;
  };
  std::vector<double> l;
  double max_overlap = 0;
  FrameProbe probe([&](const Frame& f) {
    l.push_back(angular_momentum(f.discs));
    max_overlap = std::max(
        max_overlap, f.discs.radius[0] + f.discs.radius[1] -
                         std::hypot(f.discs.x[0] - f.discs.x[1], f.discs.y[0] - f.discs.y[1]));
  });
  CancelToken cancel;
  ASSERT_EQ(sim.run(probe, cancel).status, RunStatus::succeeded);
  ASSERT_GT(max_overlap, 0) << "the discs must collide for this test to mean anything";
  for (double v : l) EXPECT_NEAR(v, l.front(), 1e-12 * std::abs(l.front()) + 1e-13);
  // The collision exchanged spin: the torques acted.
  EXPECT_GT(std::abs(sim.discs().omega[0] - 3.0), 1e-3);
}

TEST(Conservation, NewtonsThirdLawInADensePackingWithEveryLaw) {
  ContactModel model = testing::hertz(1e4, 30);
  model.tangential = testing::spring(8e3, 20, 0.4, 0.32);
  model.rolling = testing::spring(2e3, 10, 0.1, 0.08);
  model.rotation_threshold = RotationThreshold{0.2};
  auto discs = grid_gas(12, 1.0, 0.5, 0.56, 0.2, 11);
  Scene scene = listed_scene(discs, {12, 12}, model, 1e-4, 50, false);
  Simulation sim(scene);
  CancelToken cancel;
  RunObserver none;
  ASSERT_EQ(sim.run(none, cancel).status, RunStatus::succeeded);
  const auto& d = sim.discs();
  double sx = 0, sy = 0, scale = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    sx += d.fx[i];
    sy += d.fy[i];
    scale += std::abs(d.fx[i]) + std::abs(d.fy[i]);
  }
  ASSERT_GT(scale, 1.0);
  EXPECT_LT(std::abs(sx), 1e-12 * scale);
  EXPECT_LT(std::abs(sy), 1e-12 * scale);
}

}  // namespace
}  // namespace shearcell
