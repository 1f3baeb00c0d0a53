// A pair across a periodic or Lees-Edwards boundary feels what it feels in the bulk.
#include <gtest/gtest.h>

#include <cmath>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

ContactModel full_model() {
  ContactModel model = testing::hertz(1e4, 30);
  model.tangential = testing::spring(8e3, 20, 0.4, 0.32);
  model.rolling = testing::spring(2e3, 10, 0.1, 0.08);
  return model;
}

struct PairForces {
  double fx, fy, torque_i, torque_j;
};

/// Forces of the first pass on a two-disc packing in the given cell.
PairForces first_pass(BoundaryType type, const Snapshot& packing) {
  Scene scene;
  scene.particles.from_file = "in-memory";
  scene.boundary.type = type;
  scene.contact = full_model();
  Stage run;
  run.kind = StageKind::run;
  run.steps = 1;
  scene.protocol = {run};
  scene.integration.dt = 1e-4;
  Simulation sim(scene, packing, true);
  EXPECT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  const auto& d = sim.discs();
  return {d.fx[0], d.fy[0], d.torque[0], d.torque[1]};
}

Snapshot pair_packing(double xi, double yi, double xj, double yj, double vxj) {
  Snapshot s;
  s.discs.add(xi, yi, 0.5, 1.0, DiscKind::free);
  s.discs.add(xj, yj, 0.4, 1.0, DiscKind::free);
  s.discs.vx = {0.3, vxj};
  s.discs.vy = {-0.2, 0.1};
  s.discs.omega = {1.0, -0.5};
  s.cell.lx = 20;
  s.cell.ly = 20;
  return s;
}

void expect_same(const PairForces& a, const PairForces& b) {
  const double scale = std::abs(a.fx) + std::abs(a.fy);
  ASSERT_GT(scale, 0.1) << "the pair must be in contact";
  EXPECT_NEAR(a.fx, b.fx, 1e-11 * scale);
  EXPECT_NEAR(a.fy, b.fy, 1e-11 * scale);
  EXPECT_NEAR(a.torque_i, b.torque_i, 1e-11 * scale);
  EXPECT_NEAR(a.torque_j, b.torque_j, 1e-11 * scale);
}

// j sits at (-0.6, -0.55) from i: in contact (0.814 < 0.9).
TEST(Boundaries, PairAcrossThePeriodicXBoundary) {
  const PairForces bulk = first_pass(BoundaryType::periodic, pair_packing(10, 10, 9.4, 9.45, 0.0));
  const PairForces across =
      first_pass(BoundaryType::periodic, pair_packing(0.3, 10, 19.7, 9.45, 0.0));
  expect_same(bulk, across);
}

TEST(Boundaries, PairAcrossThePeriodicYBoundary) {
  const PairForces bulk = first_pass(BoundaryType::periodic, pair_packing(10, 10, 9.4, 9.45, 0.0));
  const PairForces across =
      first_pass(BoundaryType::periodic, pair_packing(10, 0.3, 9.4, 19.75, 0.0));
  expect_same(bulk, across);
}

TEST(Boundaries, PairAcrossTheLeesEdwardsBoundarySeesTheShiftedMovingImage) {
  const double offset = 3.7, rate = 0.05, ly = 20;
  const PairForces bulk =
      first_pass(BoundaryType::lees_edwards, pair_packing(10, 10, 9.4, 9.45, 0.0));
  // i near the bottom; j's image below it is j shifted by -offset in x and moving
  // -rate*ly in x, so j itself sits at the top, offset in x and faster by rate*ly.
  Snapshot packing = pair_packing(10, 0.3, 9.4 + offset, 0.3 - 0.55 + ly, rate * ly);
  packing.cell.le_offset = offset;
  packing.cell.shear_rate = rate;
  const PairForces across = first_pass(BoundaryType::lees_edwards, packing);
  expect_same(bulk, across);
}

TEST(Boundaries, RigidRotationKeepsTheTangentialSpring) {
  // Discs in contact, turning rigidly about their centre of mass with the same spin:
  // the contact point has no relative tangential velocity, so the spring (a scalar along
  // t, carried with the pair) must come out of the pass unchanged.
  const double omega = 2.0;
  Snapshot s;
  s.discs.add(10.45, 10, 0.5, 1.0, DiscKind::free);
  s.discs.add(9.55, 10, 0.5, 1.0, DiscKind::free);
  // v = omega z x (r - c), c = (10, 10)
  s.discs.vx = {0, 0};
  s.discs.vy = {omega * 0.45, -omega * 0.45};
  s.discs.omega = {omega, omega};
  s.cell.lx = s.cell.ly = 20;
  s.springs = {{0, 1, 1e-4, 0, 0, 0}};
  Scene scene;
  scene.particles.from_file = "in-memory";
  scene.boundary.type = BoundaryType::periodic;
  scene.contact = full_model();
  scene.contact.rolling.reset();
  scene.contact.tangential->damping = 0;
  Stage run;
  run.kind = StageKind::run;
  run.steps = 1;
  scene.protocol = {run};
  scene.integration.dt = 1e-4;
  Simulation sim(scene, s, false);
  const auto springs = sim.snapshot().springs;
  ASSERT_EQ(springs.size(), 1u);
  EXPECT_NEAR(springs[0].xi_t, 1e-4, 1e-15);
  // And the force it exerts is tangential to the current normal (n = x): along y.
  EXPECT_NEAR(sim.discs().fy[0], -8e3 * 0.25 * 1e-4, 1e-9);
}

}  // namespace
}  // namespace shearcell
