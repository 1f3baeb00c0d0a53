// Each stage runs the instantiation of exactly the laws its scene names.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

using testing::listed_scene;

std::vector<ListedDisc> oblique_pair() {
  return {{{10.3, 10.1}, 0.5, {-1.0, 0.6}, 1.0}, {{9.3, 9.8}, 0.4, {0.7, -0.3}, -0.5}};
}

TEST(LawSelection, FrictionWithZeroCoefficientMovesLikeNoFrictionBlock) {
  ContactModel bare = testing::hertz(1e5, 20);
  ContactModel zero = bare;
  zero.tangential = testing::spring(2e4, 10, 0.0, 0.0);
  zero.rolling = testing::spring(5e3, 5, 0.0, 0.0);
  Simulation a(listed_scene(oblique_pair(), {20, 20}, bare, 1e-4, 3000, false));
  Simulation b(listed_scene(oblique_pair(), {20, 20}, zero, 1e-4, 3000, false));
  RunObserver none;
  CancelToken cancel;
  ASSERT_EQ(a.run(none, cancel).status, RunStatus::succeeded);
  ASSERT_EQ(b.run(none, cancel).status, RunStatus::succeeded);
  EXPECT_EQ(a.info().contact_laws, "hertz");
  EXPECT_EQ(b.info().contact_laws, "hertz+tangential+rolling");
  ASSERT_NE(a.discs().vx[0], -1.0) << "the discs must have collided";
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(a.discs().x[i], b.discs().x[i], 1e-12);
    EXPECT_NEAR(a.discs().vy[i], b.discs().vy[i], 1e-12);
    EXPECT_NEAR(a.discs().omega[i], b.discs().omega[i], 1e-12);
  }
}

TEST(LawSelection, WithoutTorqueLawsSpinIsCarriedButNeverChanged) {
  Simulation sim(listed_scene(oblique_pair(), {20, 20}, testing::hertz(1e5), 1e-4, 3000, false));
  RunObserver none;
  CancelToken cancel;
  ASSERT_EQ(sim.run(none, cancel).status, RunStatus::succeeded);
  EXPECT_EQ(sim.discs().omega[0], 1.0);
  EXPECT_NEAR(sim.discs().angle[0], 1.0 * 3000 * 1e-4, 1e-9);
}

TEST(LawSelection, StageOverrideReplacesTheScenesModel) {
  Scene scene = listed_scene(oblique_pair(), {20, 20}, testing::hertz(1e5), 1e-4, 10, false);
  ContactModel frictional = testing::hertz(1e5);
  frictional.tangential = testing::spring(2e4, 10, 0.4, 0.32);
  scene.protocol[0].contact = frictional;
  Simulation sim(scene);
  EXPECT_EQ(sim.info().contact_laws, "hertz+tangential");
  scene.protocol.push_back(scene.protocol[0]);
  scene.protocol[1].contact.reset();
  Simulation two_stages(scene);
  EXPECT_EQ(two_stages.info().contact_laws, "run: hertz+tangential; run: hertz");
}

}  // namespace
}  // namespace shearcell

namespace shearcell {
namespace {

TEST(Outputs, AStageEndOnAScheduledStepGivesOneRecord) {
  Scene scene =
      testing::listed_scene(oblique_pair(), {20, 20}, testing::hertz(1e5), 1e-4, 1000, false);
  scene.output.observables_every = Interval{IntervalUnit::steps, 100};
  scene.protocol.push_back(scene.protocol[0]);  // two stages, both ending on the schedule
  class Steps : public RunObserver {
   public:
    void on_observables(const ObservableRecord& r) override { steps.push_back(r.step); }
    std::vector<std::int64_t> steps;
  } seen;
  Simulation sim(scene);
  CancelToken cancel;
  ASSERT_EQ(sim.run(seen, cancel).status, RunStatus::succeeded);
  ASSERT_EQ(seen.steps.size(), 21u);  // steps 0, 100, ..., 2000
  for (std::size_t k = 0; k < seen.steps.size(); ++k)
    EXPECT_EQ(seen.steps[k], static_cast<std::int64_t>(100 * k));
}

}  // namespace
}  // namespace shearcell
