// Numerical failures and set-up errors are diagnoses, never crashes or silent NaNs.
#include <gtest/gtest.h>

#include <cmath>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

using testing::listed_scene;

TEST(Failures, ExcessiveOverlapStopsTheRunNamingStepAndDisc) {
  // A time step of the order of the contact time: the discs run deep into each other.
  std::vector<ListedDisc> discs = {{{10.6, 10}, 0.5, {-5, 0}, 0}, {{9.4, 10}, 0.5, {5, 0}, 0}};
  Scene scene = listed_scene(discs, {20, 20}, testing::hertz(1e4), 0.01, 1000, false);
  scene.integration.max_overlap = 0.1;
  Simulation sim(scene);
  RunObserver none;
  CancelToken cancel;
  const RunResult r = sim.run(none, cancel);
  ASSERT_EQ(r.status, RunStatus::failed);
  ASSERT_TRUE(r.failure);
  EXPECT_EQ(r.failure->kind, "numerical_instability");
  ASSERT_TRUE(r.failure->step);
  EXPECT_GT(*r.failure->step, 0);
  ASSERT_TRUE(r.failure->disc);
  EXPECT_TRUE(*r.failure->disc == 0 || *r.failure->disc == 1);
  EXPECT_NE(r.failure->message.find("overlap"), std::string::npos);
  EXPECT_NE(r.failure->hint.find("time step"), std::string::npos);
  for (double v : sim.discs().vx) EXPECT_TRUE(std::isfinite(v));
}

TEST(Failures, DtFractionWithoutAnyContactTimeIsASetupError) {
  std::vector<ListedDisc> discs = {{{5, 5}, 0.5, {0, 0}, 0}, {{8, 5}, 0.5, {0, 0}, 0}};
  Scene scene = listed_scene(discs, {20, 20}, testing::hertz(1e4), 0, 10, false);
  scene.integration.dt.reset();
  scene.integration.dt_fraction = 0.02;
  Simulation sim(scene);
  ASSERT_TRUE(sim.setup_failure());
  EXPECT_EQ(sim.setup_failure()->kind, "invalid_scene");
  EXPECT_NE(sim.setup_failure()->hint.find("characteristic_overlap"), std::string::npos);
  RunObserver none;
  CancelToken cancel;
  EXPECT_EQ(sim.run(none, cancel).status, RunStatus::failed);
}

TEST(Failures, CellTooSmallForTheDiscsIsASetupError) {
  std::vector<ListedDisc> discs = {{{1, 1}, 0.5, {0, 0}, 0}};
  Scene scene = listed_scene(discs, {2.0, 2.0}, testing::hertz(1e4), 1e-3, 10, false);
  Simulation sim(scene);
  ASSERT_TRUE(sim.setup_failure());
  EXPECT_NE(sim.setup_failure()->message.find("too small"), std::string::npos);
}

TEST(Failures, TimeStepIsReportedAgainstTheContactTime) {
  std::vector<ListedDisc> discs = {{{5, 5}, 0.25, {1, 0}, 0}, {{8, 5}, 0.5, {0, 0}, 0}};
  ContactModel linear;
  linear.normal = {NormalModel::linear, 1e4, 0};
  Scene scene = listed_scene(discs, {20, 20}, linear, 0, 10, false);
  scene.integration.dt.reset();
  scene.integration.dt_fraction = 0.05;
  Simulation sim(scene);
  ASSERT_FALSE(sim.setup_failure());
  const double m_ij = 0.5 * std::numbers::pi * 0.25 * 0.25;
  EXPECT_NEAR(sim.info().t_c, std::numbers::pi * std::sqrt(m_ij / 1e4), 1e-12);
  EXPECT_NEAR(sim.info().dt_over_t_c, 0.05, 1e-12);
}

}  // namespace
}  // namespace shearcell

namespace shearcell {
namespace {

TEST(Failures, CompressThatCannotFinishFailsAtItsStepCap) {
  Scene s;
  s.particles.count = 32;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.boundary.type = BoundaryType::lees_edwards;
  s.boundary.confining_pressure = 1.0;
  s.contact = testing::hertz(1e4, 50);
  Stage compress;
  compress.kind = StageKind::compress;
  compress.until.kinetic_energy_per_disc = 1e-12;
  compress.max_steps = 2000;
  s.protocol = {compress};
  Simulation sim(s);
  RunObserver none;
  CancelToken cancel;
  const RunResult r = sim.run(none, cancel);
  ASSERT_EQ(r.status, RunStatus::failed);
  EXPECT_EQ(r.failure->kind, "resource_limit");
  EXPECT_NE(r.failure->message.find("max_steps = 2000"), std::string::npos);
  EXPECT_EQ(r.cursor.stage_step, 2000);
  // Frictionless already: the hint does not offer to drop the friction.
  EXPECT_EQ(r.failure->hint.find("without friction"), std::string::npos) << r.failure->hint;
  EXPECT_EQ(r.failure->hint.find("still settling"), std::string::npos) << "not at its pressure";

  // With friction it does; at its pressure, the packing is said to be still settling.
  s.contact.tangential = testing::spring(8e3, 25, 0.4, 0.32);
  s.protocol[0].max_steps = 600000;
  s.protocol[0].until.kinetic_energy_per_disc = 1e-300;  // never at rest enough
  Simulation frictional(s);
  const RunResult at_pressure = frictional.run(none, cancel);
  ASSERT_EQ(at_pressure.status, RunStatus::failed);
  const std::string& hint = at_pressure.failure->hint;
  EXPECT_NE(hint.find("without friction"), std::string::npos) << hint;
  EXPECT_EQ(hint.rfind("the pressure holds its target and the discs are still settling", 0), 0u)
      << hint << " / " << at_pressure.failure->message;
}

}  // namespace
}  // namespace shearcell
