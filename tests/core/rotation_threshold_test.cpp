// The rotation threshold mu_c (physics.md): |T_i| < mu_c R_i S_i blocks disc i.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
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

// --- The readings (physics.md "Readings"), each decided on one force pass of a disc held
// between two opposite neighbours and spinning against them.

struct OnePass {
  double torque = 0;          ///< T_0 before the threshold
  double rolling_torque = 0;  ///< its rolling part
  double normal_sum = 0;      ///< S_0 = sum |f_n|
  double torque_after = 0;    ///< T_0 after the threshold
  double omega_after = 0;     ///< omega_0 at the end of the step
  bool blocked = false;
  std::vector<std::string> warnings;
};

constexpr double kSpin = 2.0;

OnePass pinched_spinning_disc(std::optional<RotationThreshold> threshold) {
  ContactModel model = testing::hertz(1e4, 0);
  model.tangential = testing::spring(1e4, 20, 10, 10);  // mu large: static, damping-driven
  model.rolling = testing::spring(1e4, 20, 10, 10);
  model.rotation_threshold = threshold;
  std::vector<ListedDisc> discs = {
      {{10, 10}, 0.5, {0, 0}, kSpin}, {{10.95, 10}, 0.5, {0, 0}, 0}, {{9.05, 10}, 0.5, {0, 0}, 0}};
  Scene scene = listed_scene(discs, {20, 20}, model, 1e-6, 1);
  Simulation sim(scene);
  FrameProbe probe([](const Frame&) {});
  CancelToken cancel;
  EXPECT_EQ(sim.run(probe, cancel).status, RunStatus::succeeded);
  const DiscState& d = sim.discs();
  OnePass out;
  out.torque = d.contact_torque[0];
  out.rolling_torque = d.rolling_torque.empty() ? 0 : d.rolling_torque[0];
  out.normal_sum = d.normal_sum[0];
  out.torque_after = d.torque[0];
  out.omega_after = d.omega[0];
  out.blocked = d.blocked[0] != 0;
  out.warnings = sim.info().warnings;
  return out;
}

RotationThreshold reading(double mu_c) {
  return RotationThreshold{mu_c};
}

TEST(ThresholdReadings, TheFirstPassIsTheSameWhateverTheReading) {
  const OnePass free_disc = pinched_spinning_disc(std::nullopt);
  ASSERT_LT(free_disc.torque, 0);  // the neighbours resist the spin
  EXPECT_EQ(free_disc.normal_sum, 0.0) << "no threshold in the scene: S_i is not summed";
  const OnePass never_blocks = pinched_spinning_disc(reading(0));
  EXPECT_EQ(never_blocks.torque, free_disc.torque);
  EXPECT_FALSE(never_blocks.blocked);
  EXPECT_NEAR(never_blocks.normal_sum, 2 * 1e4 * std::pow(0.05, 1.5) * std::sqrt(0.25), 1e-6)
      << "two Hertz contacts of overlap 0.05 (less what the pushed discs moved), R_ij = 0.25";
  RotationThreshold r = reading(0);
  r.torque = ThresholdTorque::sliding_only;
  const OnePass split = pinched_spinning_disc(r);
  EXPECT_EQ(split.torque, free_disc.torque);
  EXPECT_LT(split.rolling_torque, 0);  // rolling resists too, and is a part of T
  EXPECT_GT(std::abs(split.torque), std::abs(split.rolling_torque));
}

TEST(ThresholdReadings, MagnitudeOfSumCancelsOppositeContacts) {
  // Equal and opposite normal forces: sum |f_n| = 2 f_n but |sum f_n n| = 0, so only the
  // default reading blocks, at any mu_c.
  RotationThreshold r = reading(1e6);
  EXPECT_TRUE(pinched_spinning_disc(r).blocked);
  r.force_sum = ThresholdForceSum::magnitude_of_sum;
  const OnePass vector_sum = pinched_spinning_disc(r);
  EXPECT_FALSE(vector_sum.blocked);
  EXPECT_EQ(vector_sum.torque_after, vector_sum.torque);  // unblocked: the torque acts
  EXPECT_NE(vector_sum.omega_after, 0.0);
}

TEST(ThresholdReadings, LeverRijHalvesTheResistanceOfEqualDiscs) {
  // Equal discs: R_ij = R_i / 2. A mu_c with mu_c R_i S = 1.5 |T| blocks with lever R_i and
  // not with R_ij (0.75 |T|).
  const OnePass ref = pinched_spinning_disc(reading(0));  // mu_c = 0 never blocks
  RotationThreshold r = reading(1.5 * std::abs(ref.torque) / (0.5 * ref.normal_sum));
  EXPECT_TRUE(pinched_spinning_disc(r).blocked);
  r.lever = ThresholdLever::R_ij;
  EXPECT_FALSE(pinched_spinning_disc(r).blocked);
  r.mu_c *= 4;  // 1.5 |T| again
  EXPECT_TRUE(pinched_spinning_disc(r).blocked);
}

TEST(ThresholdReadings, SlidingOnlyLeavesTheRollingTorqueOut) {
  RotationThreshold r = reading(0);
  r.torque = ThresholdTorque::sliding_only;
  const OnePass ref = pinched_spinning_disc(r);
  const double total = std::abs(ref.torque), sliding = std::abs(ref.torque - ref.rolling_torque);
  ASSERT_LT(sliding, total);
  // A resistance between the two: the total torque beats it, the sliding part does not.
  const double mu_c = 0.5 * (total + sliding) / (0.5 * ref.normal_sum);
  EXPECT_FALSE(pinched_spinning_disc(reading(mu_c)).blocked);
  r.mu_c = mu_c;
  EXPECT_TRUE(pinched_spinning_disc(r).blocked);
}

TEST(ThresholdReadings, ResetChoosesWhatABlockedDiscLoses) {
  RotationThreshold r = reading(1e6);
  const OnePass both = pinched_spinning_disc(r);
  EXPECT_TRUE(both.blocked);
  EXPECT_EQ(both.torque_after, 0.0);
  EXPECT_EQ(both.omega_after, 0.0);
  EXPECT_TRUE(both.warnings.empty());

  r.reset = ThresholdReset::omega_only;
  const OnePass omega_only = pinched_spinning_disc(r);
  EXPECT_TRUE(omega_only.blocked);
  EXPECT_EQ(omega_only.torque_after, omega_only.torque);
  // omega zeroed, then the kept torque's half kick: T dt / (2 J), J = m R^2 / 2.
  const double j = 0.5 * testing::disc_mass(0.5) * 0.25;
  EXPECT_NEAR(omega_only.omega_after, omega_only.torque * 1e-6 / (2 * j), 1e-12);
  ASSERT_EQ(omega_only.warnings.size(), 1u);
  EXPECT_NE(omega_only.warnings[0].find("dt_fraction"), std::string::npos);

  r.reset = ThresholdReset::torque_only;
  const OnePass torque_only = pinched_spinning_disc(r);
  EXPECT_TRUE(torque_only.blocked);
  EXPECT_EQ(torque_only.torque_after, 0.0);
  // No torque in the second half kick: the spin is kept, above the free disc's.
  EXPECT_NEAR(torque_only.omega_after, kSpin, 1e-3);
  EXPECT_GT(torque_only.omega_after, pinched_spinning_disc(std::nullopt).omega_after);
}

}  // namespace
}  // namespace shearcell
