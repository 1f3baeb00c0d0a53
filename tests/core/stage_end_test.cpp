// A shear stage with until.critical_state ends when the observer says so
// (RunObserver::stage_may_end), at that record; its strain is the cap otherwise.
#include <gtest/gtest.h>

#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

/// Four discs on a square lattice in a Lees-Edwards box: shear then a short run.
Scene lattice_shear(bool until_critical_state) {
  std::vector<ListedDisc> discs;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) discs.push_back({{1.0 + 2.0 * i, 1.0 + 2.0 * j}, 0.5});
  Scene s = testing::listed_scene(discs, {4.0, 4.0}, testing::hertz(1e3, 5), 1e-3, 1, false);
  s.boundary.type = BoundaryType::lees_edwards;
  Stage shear;
  shear.kind = StageKind::shear;
  shear.shear_rate = 1.0;
  shear.strain = 0.5;
  shear.until.critical_state = until_critical_state;
  Stage after;
  after.kind = StageKind::run;
  after.steps = 20;
  s.protocol = {shear, after};
  s.output.observables_every = Interval{IntervalUnit::strain, 0.01};
  return s;
}

/// Agrees that the stage may end at its n-th shear record (never when n = 0).
struct EndAfter : RunObserver {
  explicit EndAfter(int at) : accept_at(at) {}
  int accept_at;
  int asked = 0;
  std::vector<ObservableRecord> shear, later;
  void on_observables(const ObservableRecord& r) override {
    (r.stage == "shear" ? shear : later).push_back(r);
  }
  bool stage_may_end(const ObservableRecord& r) override {
    EXPECT_EQ(r.stage, "shear");
    ++asked;
    return accept_at > 0 && asked >= accept_at;
  }
};

TEST(StageEnd, ShearEndsAtTheRecordTheObserverAccepts) {
  Simulation sim(lattice_shear(true));
  ASSERT_FALSE(sim.setup_failure())
      << sim.setup_failure()->kind << ": " << sim.setup_failure()->message << " "
      << sim.setup_failure()->hint;
  EndAfter obs(10);
  const RunResult r = testing::run_to_end(sim, obs);
  ASSERT_EQ(r.status, RunStatus::succeeded);
  // Records at strain 0, 0.01, ..., 0.09: the tenth ends the stage, with no extra record.
  ASSERT_EQ(obs.shear.size(), 10u);
  EXPECT_NEAR(obs.shear.back().strain, 0.09, 1e-6);
  EXPECT_EQ(obs.asked, 10);
  // The next stage runs from there.
  ASSERT_FALSE(obs.later.empty());
  EXPECT_EQ(obs.later.back().stage, "run");
  EXPECT_NEAR(r.cursor.strain, 0.09, 1e-6);
}

TEST(StageEnd, WithoutAVerdictTheStrainIsTheCap) {
  Simulation sim(lattice_shear(true));
  EndAfter obs(0);
  const RunResult r = testing::run_to_end(sim, obs);
  ASSERT_EQ(r.status, RunStatus::succeeded);
  EXPECT_NEAR(r.cursor.strain, 0.5, 1e-9);
  EXPECT_GE(obs.asked, 50);
}

TEST(StageEnd, AStageWithoutUntilNeverAsks) {
  Simulation sim(lattice_shear(false));
  EndAfter obs(1);  // would end it at once if asked
  const RunResult r = testing::run_to_end(sim, obs);
  ASSERT_EQ(r.status, RunStatus::succeeded);
  EXPECT_EQ(obs.asked, 0);
  EXPECT_NEAR(r.cursor.strain, 0.5, 1e-9);
}

}  // namespace
}  // namespace shearcell
