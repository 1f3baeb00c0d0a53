// The neighbour list under Lees-Edwards shear, a compression and a barostat: it is rebuilt
// when the motion about the streaming profile (plus the profile's shear of the pairs, or
// the cell's contraction of them) could close a skin, not when the absolute motion could,
// so a tall sheared or a large compressed cell rebuilds rarely; and it never misses a
// touching pair, which a brute-force search over all pairs checks every few steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>

#include "cell_control.h"
#include "integrator.h"
#include "world.h"

namespace shearcell {
namespace {

/// Discs scattered over a tall Lees-Edwards cell, moving with the streaming profile of
/// `rate` plus a random velocity of size `noise` (no forces: the motion is kinematic).
World sheared_world(double rate, double noise) {
  World w;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  w.cell.lx = 20;
  w.cell.ly = 100;
  w.cell.shear_rate = rate;
  for (int k = 0; k < 1000; ++k) {
    const double y = w.cell.ly * unit(rng);
    const auto i = w.d.add(w.cell.lx * unit(rng), y, 0.25 + 0.25 * unit(rng), 1.0, DiscKind::free);
    w.d.vx[i] = rate * (y - 0.5 * w.cell.ly) + noise * (2 * unit(rng) - 1);
    w.d.vy[i] = noise * (2 * unit(rng) - 1);
  }
  EXPECT_FALSE(w.finish(BoundaryType::lees_edwards, 0.15));
  w.list.build(w.d, w.geometry(), w.skin, false);
  return w;
}

/// Pairs (i < j) whose nearest images overlap, by a search over all pairs.
std::set<std::pair<std::int32_t, std::int32_t>> touching_pairs(const World& w) {
  std::set<std::pair<std::int32_t, std::int32_t>> out;
  const CellGeometry g = w.geometry();
  for (std::size_t i = 0; i < w.size(); ++i)
    for (std::size_t j = i + 1; j < w.size(); ++j) {
      double dx = w.d.x[i] - w.d.x[j], dy = w.d.y[i] - w.d.y[j], dvx = 0;
      g.nearest_image(dx, dy, dvx);
      const double r = w.d.radius[i] + w.d.radius[j];
      if (dx * dx + dy * dy < r * r)
        out.insert({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)});
    }
  return out;
}

TEST(NeighborList, LeesEdwardsShearRebuildsOnTheMotionAboutTheProfileAndMissesNoContact) {
  Scene scene;
  scene.boundary.type = BoundaryType::lees_edwards;
  CellControl cells(scene);
  const double dt = 0.01;
  cells.set_times({dt, 0});
  // The image above moves by rate * ly * dt = 0.05 per step, a third of the skin; the
  // motion about the profile is small, so the profile's shear of the pairs (rate * dt *
  // their y separation) is what closes the skins.
  World w = sheared_world(0.05, 0.002);
  const std::int64_t steps = 1000;
  std::int64_t checked = 0;
  for (std::int64_t step = 1; step <= steps; ++step) {
    kick_and_drift(w, dt, {});
    cells.advance_lees_edwards(w);
    wrap_free_discs(w);
    w.refresh_list();
    if (step % 20 != 0) continue;
    std::set<std::pair<std::int32_t, std::int32_t>> listed;
    for (std::size_t k = 0; k < w.list.size(); ++k)
      listed.insert({w.list.first_[k], w.list.second_[k]});
    const auto touching = touching_pairs(w);
    ASSERT_FALSE(touching.empty());
    for (const auto& p : touching)
      ASSERT_TRUE(listed.count(p)) << "step " << step << ": touching pair " << p.first << "-"
                                   << p.second << " is not listed";
    checked += static_cast<std::int64_t>(touching.size());
  }
  EXPECT_GT(checked, 1000);
  // Rebuilding on the absolute motion (the image's 0.05 per step alone) takes a build every
  // 3 steps; about the profile the discs move by 0.00003 per step and the bound on the
  // profile's shear of a pair grows by ~0.0005 per step: a build every ~250 steps.
  // (Without that bound the list misses contacts: the brute-force check fails.)
  EXPECT_LT(w.list.builds(), steps / 30) << "builds: " << w.list.builds();
  EXPECT_GE(w.list.builds(), 3);  // the list does go stale, and is rebuilt
}

/// Asserts that every touching pair of `w` is listed; returns how many there are.
std::int64_t check_every_contact_listed(const World& w, std::int64_t step) {
  std::set<std::pair<std::int32_t, std::int32_t>> listed;
  for (std::size_t k = 0; k < w.list.size(); ++k)
    listed.insert({w.list.first_[k], w.list.second_[k]});
  const auto touching = touching_pairs(w);
  for (const auto& p : touching)
    EXPECT_TRUE(listed.count(p)) << "step " << step << ": touching pair " << p.first << "-"
                                 << p.second << " is not listed";
  return static_cast<std::int64_t>(touching.size());
}

/// 1500 discs with random velocities of size `noise` in a periodic 60 x 60 cell.
World dilute_periodic_world(double noise) {
  World w;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  w.cell.lx = w.cell.ly = 60;
  for (int k = 0; k < 1500; ++k) {
    const auto i = w.d.add(w.cell.lx * unit(rng), w.cell.ly * unit(rng), 0.25 + 0.25 * unit(rng),
                           1.0, DiscKind::free);
    w.d.vx[i] = noise * (2 * unit(rng) - 1);
    w.d.vy[i] = noise * (2 * unit(rng) - 1);
  }
  EXPECT_FALSE(w.finish(BoundaryType::lees_edwards, 0.15));
  w.list.build(w.d, w.geometry(), w.skin, false);
  return w;
}

// A compression scales the discs and their images alike: a pair that can come to touch
// closes by the contraction times its separation, not by the cell's change of length. The
// cell of 60 shrinks by 0.12 per step at first, about the skin: counted as the images'
// motion, the list was rebuilt on every step.
TEST(NeighborList, APeriodicCompressionRebuildsOnItsContractionAndMissesNoContact) {
  Scene scene;
  scene.boundary.type = BoundaryType::lees_edwards;
  CellControl cells(scene);
  const double dt = 0.01;
  cells.set_times({dt, 0.005});  // a contraction of 0.2% per step
  Stage st;
  st.kind = StageKind::compress;
  st.solid_fraction = 0.5;
  World w = dilute_periodic_world(0.05);
  const double l0 = w.cell.lx;
  std::int64_t checked = 0;
  const std::int64_t steps = 400;
  for (std::int64_t step = 1; step <= steps; ++step) {
    kick_and_drift(w, dt, {});
    cells.compress_at_rate(w, st);
    wrap_free_discs(w);
    w.refresh_list();
    if (step % 10 == 0) checked += check_every_contact_listed(w, step);
  }
  EXPECT_LT(w.cell.lx, 0.7 * l0) << "the cell was compressed to the solid fraction";
  EXPECT_GT(checked, 5000) << "the contacts the compression made were checked";
  // A build about every 0.15 / (0.002 x (2 R_max + 4 u)) ~ 70 steps, and more often as the
  // contraction is measured from each build.
  EXPECT_LT(w.list.builds(), steps / 20) << "builds: " << w.list.builds();
  EXPECT_GE(w.list.builds(), 4);
}

// The barostat's drift scales each direction on its own: the stronger contraction bounds
// how far a pair closes; an expansion closes none.
TEST(NeighborList, ABarostatDriftRebuildsOnItsContractionAndMissesNoContact) {
  Scene scene;
  scene.boundary.type = BoundaryType::lees_edwards;
  CellControl cells(scene);
  const double dt = 0.01;
  cells.set_times({dt, 0.005});
  cells.configure(true, true);
  World w = dilute_periodic_world(0.05);
  w.cell.lx_velocity = -6;  // x shrinks by 0.1% of 60 per step, y grows
  w.cell.ly_velocity = 3;
  std::int64_t checked = 0;
  const std::int64_t steps = 400;
  const double virial[2][2] = {{0, 0}, {0, 0}};
  for (std::int64_t step = 1; step <= steps; ++step) {
    kick_and_drift(w, dt, {});
    cells.barostat_drift(w, virial);
    wrap_free_discs(w);
    w.refresh_list();
    if (step % 10 == 0) checked += check_every_contact_listed(w, step);
  }
  EXPECT_LT(w.cell.lx, 40.0);
  EXPECT_GT(checked, 1000);
  EXPECT_LT(w.list.builds(), steps / 20) << "builds: " << w.list.builds();
  EXPECT_GE(w.list.builds(), 3);
}

}  // namespace
}  // namespace shearcell

namespace shearcell {
namespace {

// Springs come back to their pairs whether the list given is in pair order (as
// export_springs() gives it, imported without a copy) or not (sorted first).
TEST(NeighborList, SpringsImportInOrderOrNot) {
  World w = sheared_world(0.0, 0.0);
  const std::size_t pairs = w.list.size();
  for (std::size_t k = 0; k < pairs; k += 3) w.list.springs.xi_t[k] = 1e-3 * double(k + 1);
  for (std::size_t k = 1; k < pairs; k += 5) w.list.springs.sliding[k] = 1;
  const std::vector<ContactSpring> exported = w.list.export_springs();
  ASSERT_GT(exported.size(), 10u);
  const PairSprings expected = w.list.springs;
  const std::vector<ContactSpring> shuffled(exported.rbegin(), exported.rend());
  for (const auto* list : {&exported, &shuffled}) {
    w.list.springs.resize(pairs);
    w.list.import_springs(*list);
    EXPECT_EQ(w.list.springs.xi_t, expected.xi_t);
    EXPECT_EQ(w.list.springs.sliding, expected.sliding);
  }
}

}  // namespace
}  // namespace shearcell
