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

/// `count` discs scattered over a periodic lx x ly cell, moving with the streaming profile
/// of `rate` plus a random velocity of size `noise` (no forces: the motion is kinematic).
World scattered_world(double lx, double ly, int count, double rate, double noise,
                      std::uint64_t seed) {
  World w;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  w.cell.lx = lx;
  w.cell.ly = ly;
  w.cell.shear_rate = rate;
  for (int k = 0; k < count; ++k) {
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

/// The cell control of a periodic (Lees-Edwards) scene, with its time step and contact time.
struct PeriodicCellControl {
  Scene scene;
  CellControl cells{scene};
  PeriodicCellControl(double dt, double t_c) {
    scene.boundary.type = BoundaryType::lees_edwards;
    cells.set_times({dt, t_c});
  }
};

/// `steps` kinematic steps of dt: drift, `move_cell` (the boundary's own motion), wrap,
/// refresh the list; every `check_every` steps, every contact checked. Returns how many.
template <class MoveCell>
std::int64_t drift_and_check(World& w, double dt, std::int64_t steps, std::int64_t check_every,
                             MoveCell&& move_cell) {
  std::int64_t checked = 0;
  for (std::int64_t step = 1; step <= steps; ++step) {
    kick_and_drift(w, dt, {});
    move_cell();
    wrap_free_discs(w);
    w.refresh_list();
    if (step % check_every == 0) checked += check_every_contact_listed(w, step);
  }
  return checked;
}

TEST(NeighborList, LeesEdwardsShearRebuildsOnTheMotionAboutTheProfileAndMissesNoContact) {
  const double dt = 0.01;
  PeriodicCellControl control(dt, 0);
  CellControl& cells = control.cells;
  // The image above moves by rate * ly * dt = 0.05 per step, a third of the skin; the
  // motion about the profile is small, so the profile's shear of the pairs (rate * dt *
  // their y separation) is what closes the skins.
  World w = scattered_world(20, 100, 1000, 0.05, 0.002, 7);  // a tall cell
  const std::int64_t steps = 1000;
  const std::int64_t checked =
      drift_and_check(w, dt, steps, 20, [&] { cells.advance_lees_edwards(w); });
  EXPECT_GT(checked, 1000);
  // Rebuilding on the absolute motion (the image's 0.05 per step alone) takes a build every
  // 3 steps; about the profile the discs move by 0.00003 per step and the bound on the
  // profile's shear of a pair grows by ~0.0005 per step: a build every ~250 steps.
  // (Without that bound the list misses contacts: the brute-force check fails.)
  EXPECT_LT(w.list.builds(), steps / 30) << "builds: " << w.list.builds();
  EXPECT_GE(w.list.builds(), 3);  // the list does go stale, and is rebuilt
}

// A compression scales the discs and their images alike: a pair that can come to touch
// closes by the contraction times its separation, not by the cell's change of length. The
// cell of 60 shrinks by 0.12 per step at first, about the skin: counted as the images'
// motion, the list was rebuilt on every step.
TEST(NeighborList, APeriodicCompressionRebuildsOnItsContractionAndMissesNoContact) {
  const double dt = 0.01;
  PeriodicCellControl control(dt, 0.005);  // a compression's contraction of 0.2% per step
  CellControl& cells = control.cells;
  Stage st;
  st.kind = StageKind::compress;
  st.solid_fraction = 0.5;
  World w = scattered_world(60, 60, 1500, 0, 0.05, 11);  // dilute, at rest on average
  const double l0 = w.cell.lx;
  const std::int64_t steps = 400;
  const std::int64_t checked =
      drift_and_check(w, dt, steps, 10, [&] { cells.compress_at_rate(w, st); });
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
  const double dt = 0.01;
  PeriodicCellControl control(dt, 0.005);
  CellControl& cells = control.cells;
  cells.configure(true, true);
  World w = scattered_world(60, 60, 1500, 0, 0.05, 11);  // dilute, at rest on average
  w.cell.lx_velocity = -6;  // x shrinks by 0.1% of 60 per step, y grows
  w.cell.ly_velocity = 3;
  const std::int64_t steps = 400;
  const double virial[2][2] = {{0, 0}, {0, 0}};
  const std::int64_t checked =
      drift_and_check(w, dt, steps, 10, [&] { cells.barostat_drift(w, virial); });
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
  World w = scattered_world(20, 100, 1000, 0.0, 0.0, 7);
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
