// The engine at the extremes of its parameters (issue 11): every case either runs to the
// end with finite observables, or stops early with a failure that names its cause. Never a
// NaN in a record. Long cases are in tests/extremes/run_long.sh; cases refused at
// validation are in tests/json/extremes_validation_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

/// Counts records and checks that every number in them is finite.
struct FiniteRecords : RunObserver {
  int records = 0, non_finite = 0;
  void on_observables(const ObservableRecord& r) override {
    ++records;
    r.for_each_scalar([&](const char*, double v) { non_finite += !std::isfinite(v); });
    r.for_each_tensor([&](const char*, const Mat2& m) {
      for (const auto& row : m)
        for (double v : row) non_finite += !std::isfinite(v);
    });
  }
};

struct Outcome {
  RunResult result;
  FiniteRecords records;
  std::optional<Failure> setup;
};

Outcome run_case(const Scene& scene) {
  Outcome out;
  Simulation sim(scene);
  out.setup = sim.setup_failure();
  out.result = testing::run_to_end(sim, out.records);
  for (double v : sim.discs().x) out.records.non_finite += !std::isfinite(v);
  return out;
}

/// Runs to the end, finite throughout.
void expect_stable(const Scene& scene) {
  const Outcome o = run_case(scene);
  EXPECT_EQ(o.result.status, RunStatus::succeeded)
      << (o.result.failure ? o.result.failure->message + "; " + o.result.failure->hint : "");
  EXPECT_GT(o.records.records, 0);
  EXPECT_EQ(o.records.non_finite, 0);
  EXPECT_TRUE(std::isfinite(o.result.diagnostics.energy.residual));
}

/// Stops with this kind of failure, whose message and hint contain the given words.
void expect_clear_failure(const Scene& scene, const std::string& kind, const std::string& cause,
                          const std::string& remedy) {
  const Outcome o = run_case(scene);
  ASSERT_EQ(o.result.status, RunStatus::failed);
  ASSERT_TRUE(o.result.failure);
  EXPECT_EQ(o.result.failure->kind, kind);
  EXPECT_NE(o.result.failure->message.find(cause), std::string::npos) << o.result.failure->message;
  EXPECT_NE(o.result.failure->hint.find(remedy), std::string::npos) << o.result.failure->hint;
  EXPECT_EQ(o.records.non_finite, 0);
}

/// A small frictional packing sheared under pressure: 36 discs, Lees-Edwards, the paper's
/// contact model at k_n = 1e4, sigma = 1, I = 1e-2, strain 0.05.
Scene small_shear() {
  return testing::small_sheared_packing(BoundaryType::lees_edwards, 36, 0.05, 11);
}

Scene with(std::function<void(Scene&)> change) {
  Scene s = small_shear();
  change(s);
  return s;
}

/// For the cases whose time step is far below the contact time (the compression is paced
/// by t_c, so it would take ages): 36 listed discs (radii 0.45 and 0.55) on a square grid
/// pressed to an overlap of ~0.02, sheared at once under the barostat for 3000 steps.
Scene lattice_shear(std::function<void(Scene&)> change) {
  Scene s = small_shear();
  s.particles.count = 0;
  const double spacing = 0.98;
  for (int k = 0; k < 36; ++k) {
    const double r = k % 2 ? 0.45 : 0.55;
    s.particles.discs.push_back(
        {{spacing * (0.5 + (k % 6)), spacing * (0.5 + (k / 6))}, r, {0, 0}, 0});
  }
  s.boundary.box = Vec2{6 * spacing, 6 * spacing};
  Stage shear;
  shear.kind = StageKind::shear;
  shear.shear_rate = 0.05;
  shear.steps = 3000;
  s.protocol = {shear};
  s.output.observables_every = Interval{IntervalUnit::steps, 500};
  change(s);
  return s;
}

TEST(Extremes, RotationThresholdZeroAndHuge) {
  expect_stable(with([](Scene& s) { s.contact.rotation_threshold->mu_c = 0; }));
  expect_stable(with([](Scene& s) { s.contact.rotation_threshold->mu_c = 1e6; }));
}

TEST(Extremes, SlidingFrictionZeroAndTen) {
  expect_stable(with([](Scene& s) { s.contact.tangential = testing::spring(8e3, 25, 0, 0); }));
  expect_stable(with([](Scene& s) { s.contact.tangential = testing::spring(8e3, 25, 10, 8); }));
}

TEST(Extremes, RollingFrictionZeroAndTen) {
  expect_stable(with([](Scene& s) { s.contact.rolling = testing::spring(2e3, 10, 0, 0); }));
  expect_stable(with([](Scene& s) { s.contact.rolling = testing::spring(2e3, 10, 10, 8); }));
}

TEST(Extremes, NoDampingAndOverdamped) {
  // Without damping the compression's drag still settles the packing; shear heats it.
  expect_stable(with([](Scene& s) {
    s.contact.normal.damping = 0;
    s.contact.tangential->damping = 0;
    s.contact.rolling->damping = 0;
  }));
  // Restitution -> 0: gamma_n = 1e4, far above critical (2 sqrt(k_eff / m_ij) ~ 100 here);
  // the damping mode sets the step (rate x dt = 0.02 pi).
  const Scene overdamped = lattice_shear([](Scene& s) { s.contact.normal.damping = 1e4; });
  EXPECT_EQ(Simulation(overdamped).info().time_step_mode, "damping");
  expect_stable(overdamped);
}

TEST(Extremes, MonodisperseAndOneToTenPolydispersity) {
  expect_stable(with([](Scene& s) {
    s.particles.radius = {RadiusDistribution::monodisperse, 0.5, 0.5};
  }));
  expect_stable(with([](Scene& s) {
    s.particles.radius = {RadiusDistribution::uniform_mass, 0.1, 1.0};
    s.particles.count = 64;
  }));
}

TEST(Extremes, VerySoftAndVeryStiffContacts) {
  // Mean overlap ~0.1 R_ij: runs, and warns about overlaps.
  {
    // The springs keep their ratio to the normal stiffness (else they set a step far
    // below the contact time and the compression, paced by t_c, takes ages).
    const Scene soft = lattice_shear([](Scene& s) {
      s.contact.normal.stiffness = 3e2;
      s.contact.tangential->stiffness = 2.4e2;
      s.contact.rolling->stiffness = 60;
    });
    const Outcome o = run_case(soft);
    ASSERT_EQ(o.result.status, RunStatus::succeeded)
        << (o.result.failure ? o.result.failure->message : "");
    EXPECT_GT(o.result.diagnostics.mean_overlap, 0.05);
    bool warned = false;
    for (const auto& w : o.result.diagnostics.warnings) warned |= w.code == "overlap";
    EXPECT_TRUE(warned);
  }
  // Mean overlap ~1e-6: k_n = 1e12 (the time step follows the stiffness).
  expect_stable(lattice_shear([](Scene& s) {
    s.contact.normal.stiffness = 1e12;
    s.contact.tangential->stiffness = 1e11;
    s.contact.rolling->stiffness = 1e10;
  }));
}

TEST(Extremes, SpringsAHundredTimesStifferThanTheNormalContactSetTheStep) {
  for (int rolling = 0; rolling < 2; ++rolling) {
    SCOPED_TRACE(rolling ? "rolling" : "tangential");
    const Scene s = lattice_shear([&](Scene& sc) {
      // k_eff of the normal contact is ~4e2 here: 100 times is k R_ij ~ 4e4.
      if (rolling)
        sc.contact.rolling->stiffness = 3e5;
      else
        sc.contact.tangential->stiffness = 3e5;
    });
    Simulation sim(s);
    ASSERT_FALSE(sim.setup_failure());
    EXPECT_EQ(sim.info().time_step_mode, rolling ? "rolling" : "tangential");
    expect_stable(s);
  }
}

TEST(Extremes, ConfiningPressureTinyAndHuge) {
  // 1e-6 at k_n = 1e4: the barostat opens the pressed grid to a stiff packing.
  expect_stable(lattice_shear([](Scene& s) { s.boundary.confining_pressure = 1e-6; }));
  // 1e6 at k_n = 1e4: the load presses discs through each other; the run stops early and
  // says that the contacts are too soft for the load.
  expect_clear_failure(with([](Scene& s) { s.boundary.confining_pressure = 1e6; }),
                       "numerical_instability", "passing through each other",
                       "contact.normal.stiffness");
}

TEST(Extremes, InertialNumberOne) {
  expect_stable(with([](Scene& s) {
    s.protocol[1].inertial_number = 1.0;
    s.protocol[1].strain = 0.5;
  }));
}

TEST(Extremes, TimeStepAtThePresetLimitAndPastStability) {
  // dt_fraction 0.5, the largest the codec accepts: finite, and the diagnostics warn.
  {
    const Outcome o = run_case(with([](Scene& s) { s.integration.dt_fraction = 0.5; }));
    EXPECT_EQ(o.records.non_finite, 0);
    if (o.result.status == RunStatus::failed) {
      EXPECT_EQ(o.result.failure->kind, "numerical_instability");
    }
    EXPECT_FALSE(o.result.diagnostics.warnings.empty());
  }
  // An absolute dt of three contact times, far past the Verlet limit (2/pi of t_c): the
  // first step drives the touching discs 0.4 into each other.
  std::vector<ListedDisc> discs = {{{5.5, 5}, 0.5, {-1, 0}, 0}, {{4.5, 5}, 0.5, {1, 0}, 0}};
  Scene pair = testing::listed_scene(discs, {12, 12}, testing::hertz(1e4), 0.2, 2000, false);
  pair.integration.max_overlap = 1;
  pair.output.observables_every = Interval{IntervalUnit::steps, 1};
  expect_clear_failure(pair, "numerical_instability", "overlap", "integration.dt_fraction");
}

TEST(Extremes, OneDiscTwoDiscsAndNoContacts) {
  std::vector<ListedDisc> one = {{{5, 5}, 0.5, {0.3, 0.1}, 1}};
  Scene single = testing::listed_scene(one, {12, 12}, testing::hertz(1e4), 1e-3, 5000, false);
  single.output.observables_every = Interval{IntervalUnit::steps, 500};
  expect_stable(single);
  std::vector<ListedDisc> two = {{{6.0, 5}, 0.5, {-1, 0}, 0}, {{4.0, 5}, 0.5, {1, 0}, 0}};
  Scene pair = testing::listed_scene(two, {12, 12}, testing::hertz(1e4), 0, 5000, false);
  pair.integration.dt.reset();
  pair.integration.dt_fraction = 0.02;
  pair.output.observables_every = Interval{IntervalUnit::steps, 500};
  expect_stable(pair);
  // Far apart and at rest: no contact, no time scale for dt_fraction (a setup error).
  std::vector<ListedDisc> apart = {{{2, 2}, 0.5, {0, 0}, 0}, {{8, 8}, 0.5, {0, 0}, 0}};
  Scene idle = testing::listed_scene(apart, {12, 12}, testing::hertz(1e4), 0, 100, false);
  idle.integration.dt.reset();
  idle.integration.dt_fraction = 0.02;
  const Outcome o = run_case(idle);
  ASSERT_TRUE(o.setup);
  EXPECT_EQ(o.setup->kind, "invalid_scene");
  EXPECT_NE(o.setup->hint.find("integration.dt"), std::string::npos);
  idle.integration.dt = 1e-3;
  idle.integration.dt_fraction.reset();
  expect_stable(idle);
}

TEST(Extremes, UndampedFrictionlessGasKeepsItsEnergy) {
  // 2e5 steps of 16 colliding discs (the 1e7-step version is in run_long.sh).
  std::vector<ListedDisc> discs;
  for (int k = 0; k < 16; ++k)
    discs.push_back({{1.5 + 3.0 * (k % 4), 1.5 + 3.0 * (k / 4)},
                     0.5,
                     {std::cos(1.7 * k), std::sin(2.3 * k)},
                     0});
  Scene gas = testing::listed_scene(discs, {12, 12}, testing::hertz(1e4), 0, 200000, false);
  gas.integration.dt.reset();
  gas.integration.dt_fraction = 0.02;
  gas.output.observables_every = Interval{IntervalUnit::steps, 20000};
  const Outcome o = run_case(gas);
  ASSERT_EQ(o.result.status, RunStatus::succeeded);
  EXPECT_EQ(o.records.non_finite, 0);
  EXPECT_LT(std::abs(o.result.diagnostics.energy.residual), 5e-3);
}

}  // namespace
}  // namespace shearcell
