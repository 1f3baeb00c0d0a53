// The rotation threshold mu_c (physics.md): |T_i| < mu_c R_i S_i blocks disc i.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

using testing::FrameProbe;
using testing::listed_scene;

/// Disc 0 at rest is struck obliquely by disc 1; returns disc 0's spin at every frame.
std::vector<double> struck_disc_spin(std::optional<double> mu_c, std::uint64_t* hash = nullptr) {
  ContactModel model = testing::hertz(1e5, 10);
  model.tangential = testing::spring(2e4, 5, 0.3, 0.24);
  if (mu_c) model.rotation_threshold = RotationThreshold{*mu_c};
  std::vector<ListedDisc> discs = {{{10, 10}, 0.5, {0, 0}, 0}, {{8.9, 10.3}, 0.5, {1.5, 0.0}, 0}};
  Scene scene = listed_scene(discs, {20, 20}, model, 5e-5, 6000);
  Simulation sim(scene);
  std::vector<double> spin;
  FrameProbe probe([&](const Frame& f) { spin.push_back(f.discs.omega[0]); });
  CancelToken cancel;
  EXPECT_EQ(sim.run(probe, cancel).status, RunStatus::succeeded);
  if (hash) *hash = sim.state_hash();
  return spin;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST(RotationThreshold, WithoutThresholdTheStruckDiscSpins) {
  EXPECT_GT(max_abs(struck_disc_spin(std::nullopt)), 0.05);
}

TEST(RotationThreshold, TorqueBelowTheThresholdDoesNotTurnTheDisc) {
  // |T| <= a mu_s |f_n| < R mu_s S: mu_c = 0.3 = mu_s already blocks every contact torque.
  for (double mu_c : {0.3, 0.5, 2.0}) EXPECT_EQ(max_abs(struck_disc_spin(mu_c)), 0.0) << mu_c;
}

TEST(RotationThreshold, TorqueAboveTheThresholdTurnsTheDisc) {
  EXPECT_GT(max_abs(struck_disc_spin(0.02)), 0.01);
}

TEST(RotationThreshold, ZeroThresholdEqualsNoThreshold) {
  std::uint64_t with_zero = 0, without = 0;
  const auto a = struck_disc_spin(0.0, &with_zero);
  const auto b = struck_disc_spin(std::nullopt, &without);
  EXPECT_EQ(a, b);
  EXPECT_EQ(with_zero, without);
}

}  // namespace
}  // namespace shearcell
