// The run diagnostics (shearcell/run_diagnostics.h): the energy balance closes where the
// integration is accurate and misses where it is not, the overlap observables, and the
// warnings that name the parameter to change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

const RunWarning* find_warning(const RunDiagnostics& d, const std::string& code) {
  for (const auto& w : d.warnings)
    if (w.code == code) return &w;
  return nullptr;
}

RunResult run_scene(const Scene& scene) {
  Simulation sim(scene);
  EXPECT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  RunObserver none;
  return testing::run_to_end(sim, none);
}

TEST(Diagnostics, UndampedHeadOnImpactConservesEnergyInTheBalance) {
  std::vector<ListedDisc> discs = {{{6.0, 5}, 0.5, {-1, 0}, 0}, {{4.0, 5}, 0.5, {1, 0}, 0}};
  Scene s = testing::listed_scene(discs, {12, 12}, testing::hertz(1e4), 0, 4000, false);
  s.integration.dt.reset();
  s.integration.dt_fraction = 0.01;
  const RunResult r = run_scene(s);
  ASSERT_EQ(r.status, RunStatus::succeeded);
  const EnergyBalance& e = r.diagnostics.energy;
  EXPECT_EQ(e.steps, 4000);
  EXPECT_EQ(e.boundary_work, 0);
  EXPECT_EQ(e.dissipation, 0);
  EXPECT_NEAR(e.scale, 1.0 * testing::disc_mass(0.5), 1e-9);  // 2 x m v^2 / 2
  EXPECT_LT(std::abs(e.residual), 1e-4);
  EXPECT_TRUE(r.diagnostics.warnings.empty());
}

TEST(Diagnostics, DampingAndSlipAreCountedAsDissipation) {
  // Oblique impact with damping, friction and rolling resistance: all the energy lost by
  // the pair must show up as dissipation, none as residual.
  std::vector<ListedDisc> discs = {{{6.0, 5.3}, 0.5, {-1, 0}, 0}, {{4.0, 5}, 0.4, {1, 0}, 3}};
  ContactModel m = testing::hertz(1e4, 30);
  m.tangential = testing::spring(8e3, 10, 0.3, 0.2);
  m.rolling = testing::spring(2e3, 5, 0.1, 0.08);
  Scene s = testing::listed_scene(discs, {12, 12}, m, 0, 6000, false);
  s.integration.dt.reset();
  s.integration.dt_fraction = 0.02;
  const RunResult r = run_scene(s);
  ASSERT_EQ(r.status, RunStatus::succeeded);
  const EnergyBalance& e = r.diagnostics.energy;
  EXPECT_LT(e.kinetic_change, -0.05 * e.scale) << "the collision must lose energy";
  EXPECT_NEAR(e.dissipation, -e.kinetic_change, 0.01 * e.scale);
  EXPECT_LT(std::abs(e.residual), 0.01);
}

/// A sheared packing of 64 discs: pressure-controlled Lees-Edwards or walls.
Scene sheared_packing(BoundaryType type, double dt_fraction, double stiffness = 1e4) {
  Scene s = testing::small_sheared_packing(type, 64, 0.1, 3);
  s.contact.normal.stiffness = stiffness;
  s.protocol[0].contact->normal.stiffness = stiffness;
  s.integration.dt_fraction = dt_fraction;
  return s;
}

TEST(Diagnostics, ShearAtTheDefaultStepClosesTheBalanceWithoutWarnings) {
  for (BoundaryType type : {BoundaryType::lees_edwards, BoundaryType::walls}) {
    SCOPED_TRACE(to_string(type));
    const RunResult r = run_scene(sheared_packing(type, 0.02));
    ASSERT_EQ(r.status, RunStatus::succeeded) << (r.failure ? r.failure->message : "");
    const RunDiagnostics& d = r.diagnostics;
    EXPECT_GT(d.energy.boundary_work, 0) << "shear does work on the grains";
    EXPECT_GT(d.energy.dissipation, 0);
    EXPECT_LT(std::abs(d.energy.residual), 0.03);
    EXPECT_GT(d.steps_per_period, 30);
    EXPECT_GT(d.max_overlap, d.mean_overlap);
    EXPECT_GT(d.mean_overlap, 0);
    EXPECT_GT(d.records, 5);
    EXPECT_TRUE(d.warnings.empty()) << d.warnings.front().message;
  }
}

/// The shear's recorded sigma_xy (contact + kinetic) against its strain.
class ShearStressRecords : public RunObserver {
 public:
  void on_observables(const ObservableRecord& r) override {
    if (r.stage != "shear") return;
    strain.push_back(r.strain);
    sigma_xy.push_back(r.stress[0][1] + r.stress_kinetic[0][1]);
    solid_fraction = r.solid_fraction;
  }
  std::vector<double> strain, sigma_xy;
  double solid_fraction = 0;
};

// At constant volume the boundary work is -V times the integral of sigma_xy over the strain.
// The ledger sums it every step from the contact virial's xy alone, per block of discs
// (PassMode::shear_virial); the records measure sigma_xy with the full record pass, an
// independent route. Both agree, and the balance closes as it does under a barostat.
TEST(Diagnostics, ConstantVolumeShearWorkIsTheIntegralOfTheRecordedShearStress) {
  Scene scene = testing::constant_volume_shear(64, 0.1, 3);
  scene.output.observables_every = Interval{IntervalUnit::steps, 2};
  Simulation sim(scene);
  ASSERT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  ShearStressRecords records;
  const RunResult r = testing::run_to_end(sim, records);
  ASSERT_EQ(r.status, RunStatus::succeeded) << (r.failure ? r.failure->message : "");
  const EnergyBalance& e = r.diagnostics.energy;
  EXPECT_GT(e.boundary_work, 0.5 * e.dissipation) << "the shear drives the dissipation";
  EXPECT_GT(e.dissipation, 0);
  EXPECT_LT(std::abs(e.residual), 0.03);

  ASSERT_GT(records.strain.size(), 1000u);
  double area = 0;
  for (std::size_t i = 0; i < sim.discs().size(); ++i)
    area += std::numbers::pi * sim.discs().radius[i] * sim.discs().radius[i];
  const double volume = area / records.solid_fraction;
  // The trapezoid over the records, from the stage's start (strain 0, the first record's
  // stress): the ledger's is the same rule over every step.
  double integral = records.sigma_xy.front() * records.strain.front();
  for (std::size_t k = 1; k < records.strain.size(); ++k)
    integral += 0.5 * (records.sigma_xy[k] + records.sigma_xy[k - 1]) *
                (records.strain[k] - records.strain[k - 1]);
  EXPECT_NEAR(e.boundary_work, -volume * integral, 5e-4 * e.boundary_work);
}

TEST(Diagnostics, ALargeStepOnAShearSceneWarnsNamingDtFraction) {
  const RunResult r = run_scene(sheared_packing(BoundaryType::lees_edwards, 0.2));
  const RunDiagnostics& d = r.diagnostics;
  EXPECT_LT(d.steps_per_period, 10);
  const RunWarning* w = find_warning(d, "steps_per_period");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->parameter, "/integration/dt_fraction");
  EXPECT_NE(w->message.find("steps per half period"), std::string::npos);
}

TEST(Diagnostics, SoftContactsWarnAboutOverlapsNamingTheStiffness) {
  const RunResult r = run_scene(sheared_packing(BoundaryType::lees_edwards, 0.02, 1e3));
  ASSERT_EQ(r.status, RunStatus::succeeded) << (r.failure ? r.failure->message : "");
  const RunDiagnostics& d = r.diagnostics;
  EXPECT_GT(d.large_overlap_fraction, 0.01);
  const RunWarning* w = find_warning(d, "overlap");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->parameter, "/contact/normal/stiffness");
}

}  // namespace
}  // namespace shearcell
