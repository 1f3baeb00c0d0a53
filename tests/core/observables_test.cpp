// Observables of hand-built configurations against their definitions (physics.md
// "Observables"): stress = (1/V) sum f d, fabric, anisotropy, coordination, rattlers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "measurement.h"
#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

Scene packing_scene(BoundaryType type, NormalModel model) {
  Scene scene;
  scene.particles.from_file = "in-memory";
  scene.boundary.type = type;
  scene.contact.normal = {model, 1e4, 0};
  Stage run;
  run.kind = StageKind::run;
  run.steps = 1;
  scene.protocol = {run};
  scene.integration.dt = 1e-4;
  return scene;
}

ObservableRecord measure(const Snapshot& packing, NormalModel model = NormalModel::linear) {
  Simulation sim(packing_scene(BoundaryType::periodic, model), packing, true);
  EXPECT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  return sim.measure();
}

TEST(Stress, TwoDiscsAlongXGiveForceTimesDistanceOverArea) {
  for (auto model : {NormalModel::linear, NormalModel::hertz}) {
    Snapshot s;
    s.discs.add(10.45, 10, 0.5, 1.0, DiscKind::free);
    s.discs.add(9.55, 10, 0.5, 1.0, DiscKind::free);
    s.cell.lx = s.cell.ly = 20;
    const ObservableRecord r = measure(s, model);
    const double h = 0.1, dist = 0.9;
    const double f =
        model == NormalModel::linear ? 1e4 * h : 1e4 * std::sqrt(0.25) * std::pow(h, 1.5);
    EXPECT_NEAR(r.stress[0][0], f * dist / 400, 1e-12);
    EXPECT_NEAR(r.stress[1][1], 0, 1e-12);
    EXPECT_NEAR(r.stress[0][1], 0, 1e-12);
    EXPECT_NEAR(r.stress[1][0], 0, 1e-12);
    // A single contact along x: fabric n n = diag(1, 0), a = 2 (F1 - F2) = 2.
    EXPECT_NEAR(r.fabric[0][0], 1, 1e-12);
    EXPECT_NEAR(r.anisotropy, 2, 1e-12);
    EXPECT_NEAR(r.anisotropy_angle, 0, 1e-12);
    EXPECT_NEAR(r.coordination, 1, 1e-12);
    EXPECT_NEAR(r.p, 0.5 * f * dist / 400, 1e-12);
    EXPECT_NEAR(r.q, 0.5 * f * dist / 400, 1e-12);
  }
}

TEST(Stress, ObliqueContactMakesTheRightShearComponents) {
  Snapshot s;
  const double c = std::cos(0.3), sn = std::sin(0.3);
  s.discs.add(10 + 0.45 * c, 10 + 0.45 * sn, 0.5, 1.0, DiscKind::free);
  s.discs.add(10 - 0.45 * c, 10 - 0.45 * sn, 0.5, 1.0, DiscKind::free);
  s.cell.lx = s.cell.ly = 20;
  const ObservableRecord r = measure(s);
  const double f = 1e4 * 0.1, dist = 0.9;
  EXPECT_NEAR(r.stress[0][1], f * dist * c * sn / 400, 1e-12);
  EXPECT_NEAR(r.stress[1][0], f * dist * c * sn / 400, 1e-12);
  EXPECT_NEAR(r.anisotropy_angle, 0.3, 1e-12);
}

TEST(Stress, MuStarBulkUsesSigmaXyAndTheAsymmetryIsTheTorqueDensity) {
  // Pair A along x, both discs spinning: tangential damping gives f_t along y, so
  // sigma_yx = f_t d / V while sigma_xy = 0, and the pair's torques sum to -d f_t.
  // Pair B along y, at rest: a pure normal force, sigma_yy > 0. mu*_bulk = -sigma_xy /
  // sigma_yy = 0 here; the transposed component would give -sigma_yx / sigma_yy != 0.
  Snapshot s;
  s.discs.add(5.45, 5, 0.5, 1.0, DiscKind::free);
  s.discs.add(4.55, 5, 0.5, 1.0, DiscKind::free);
  s.discs.add(15, 15.45, 0.5, 1.0, DiscKind::free);
  s.discs.add(15, 14.55, 0.5, 1.0, DiscKind::free);
  s.discs.omega[0] = s.discs.omega[1] = 1.0;
  s.cell.lx = s.cell.ly = 20;
  Scene scene = packing_scene(BoundaryType::periodic, NormalModel::linear);
  // A spring too soft to matter: measure() evaluates the pass again, one dt later, and the
  // spring is advanced by v_t dt before its force (k R_ij v_t dt ~ 1e-26 here).
  scene.contact.tangential = SpringLaw{1e-15, 10, 100, 100};
  Simulation sim(scene, s, true);
  ASSERT_FALSE(sim.setup_failure());
  const ObservableRecord r = sim.measure();
  const double dist = 0.9, a = 0.45, m_ij = 0.5 * std::numbers::pi * 0.25;
  const double f_t = 10 * m_ij * (2 * a * 1.0);  // -gamma m_ij v_t, v_t = -(a w + a w)
  EXPECT_NEAR(r.stress[1][0], f_t * dist / 400, 1e-12);
  EXPECT_NEAR(r.stress[0][1], 0, 1e-12);
  EXPECT_NEAR(r.stress[1][1], 1e4 * 0.1 * dist / 400, 1e-12);
  EXPECT_NEAR(r.mu_star_bulk, 0, 1e-12);
  EXPECT_NEAR(r.mu_star, 0, 1e-12);
  // sigma_xy - sigma_yx = (1/V) sum_i T_i = -dist f_t / V.
  double torque_sum = 0;
  for (double t : sim.discs().contact_torque) torque_sum += t;
  EXPECT_NEAR(torque_sum, -dist * f_t, 1e-12);
  EXPECT_NEAR(2 * r.stress_antisymmetric, torque_sum / 400, 1e-12);
}

TEST(Stress, MuStarBulkOfAnObliqueContactIsMinusSigmaXyOverSigmaYy) {
  // A contact at 120 degrees from x with a tangential force: sigma_xy != sigma_yx.
  Snapshot s;
  const double c = std::cos(2.0), sn = std::sin(2.0);
  s.discs.add(10 + 0.45 * c, 10 + 0.45 * sn, 0.5, 1.0, DiscKind::free);
  s.discs.add(10 - 0.45 * c, 10 - 0.45 * sn, 0.5, 1.0, DiscKind::free);
  s.discs.omega[0] = s.discs.omega[1] = -0.5;
  s.cell.lx = s.cell.ly = 20;
  Scene scene = packing_scene(BoundaryType::periodic, NormalModel::linear);
  scene.contact.tangential = SpringLaw{1e4, 10, 100, 100};
  Simulation sim(scene, s, true);
  const ObservableRecord r = sim.measure();
  ASSERT_GT(std::abs(r.stress[0][1] - r.stress[1][0]), 1e-3 * std::abs(r.stress[1][1]));
  EXPECT_NEAR(r.mu_star_bulk, -r.stress[0][1] / r.stress[1][1], 1e-12);
}

Snapshot square_lattice(int n, double spacing) {
  Snapshot s;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      s.discs.add((a + 0.5) * spacing, (b + 0.5) * spacing, 0.5, 1.0, DiscKind::free);
  s.cell.lx = s.cell.ly = n * spacing;
  return s;
}

TEST(Fabric, SquareLatticeIsIsotropicWithFourContacts) {
  const ObservableRecord r = measure(square_lattice(8, 0.99));
  EXPECT_NEAR(r.coordination, 4, 1e-12);
  EXPECT_NEAR(r.coordination_no_rattlers, 4, 1e-12);
  EXPECT_NEAR(r.fabric[0][0], 0.5, 1e-12);
  EXPECT_NEAR(r.fabric[1][1], 0.5, 1e-12);
  EXPECT_NEAR(r.anisotropy, 0, 1e-12);
  // 64 discs, each owning one x and one y contact of force k h at distance 0.99
  const double sigma = 64 * 1e4 * 0.01 * 0.99 / (7.92 * 7.92);
  EXPECT_NEAR(r.stress[0][0], sigma, 1e-9);
  EXPECT_NEAR(r.stress[1][1], sigma, 1e-9);
  EXPECT_NEAR(r.q, 0, 1e-9);
  EXPECT_NEAR(r.solid_fraction, 64 * std::numbers::pi * 0.25 / (7.92 * 7.92), 1e-12);
}

TEST(Fabric, HexagonalLatticeIsIsotropicWithSixContacts) {
  const double a = 0.99, row = a * std::sqrt(3.0) / 2;
  const int n = 8, m = 8;  // m even: the lattice closes over the periodic cell
  Snapshot s;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i)
      s.discs.add((i + 0.5 * (j % 2) + 0.25) * a, (j + 0.5) * row, 0.5, 1.0, DiscKind::free);
  s.cell.lx = n * a;
  s.cell.ly = m * row;
  const ObservableRecord r = measure(s);
  EXPECT_NEAR(r.coordination, 6, 1e-12);
  EXPECT_NEAR(r.anisotropy, 0, 1e-12);
  EXPECT_NEAR(r.fabric[0][0], 0.5, 1e-12);
  EXPECT_NEAR(r.q / r.p, 0, 1e-9);
}

TEST(Coordination, RattlersAreRemovedRepeatedly) {
  // A triangle 0-1-2 with a dangling chain 0-3-4 and a loose disc 5.
  DiscState d;
  for (int k = 0; k < 6; ++k) d.add(0, 0, 0.5, 1.0, DiscKind::free);
  std::vector<ContactEnds> contacts = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {3, 4}};
  EXPECT_NEAR(coordination_without_rattlers(d, contacts), 2.0, 1e-12);
  // A wall disc never counts as a rattler: a chain ending on a wall stays.
  d.kind[4] = DiscKind::bottom_wall;
  // Kept: 0, 1, 2 and 3 (3 touches 0 and the wall); their contacts, the wall's included:
  // 0: 3, 1: 2, 2: 2, 3: 2.
  EXPECT_NEAR(coordination_without_rattlers(d, contacts), 9.0 / 4.0, 1e-12);
}

TEST(Coordination, LooseDiscCountsInZButNotWithoutRattlers) {
  Snapshot s = square_lattice(6, 0.99);
  // a small disc in the hole at the centre of four lattice discs, touching none
  s.discs.add(0.99 * 2, 0.99 * 2, 0.1, 1.0, DiscKind::free);
  const ObservableRecord r = measure(s);
  EXPECT_NEAR(r.coordination, 4.0 * 36 / 37, 1e-12);
  EXPECT_NEAR(r.coordination_no_rattlers, 4.0, 1e-12);
}

}  // namespace
}  // namespace shearcell
