// The Z-curve numbering of a packing (DiscState::renumber_along_z_curve, used by the
// packing generator): a permutation that moves every array with its disc and gives
// neighbours near numbers, so that a pair's discs sit near each other in memory and each
// thread's share of the discs is a compact region.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "cell_geometry.h"
#include "neighbor_list.h"
#include "packing_generator.h"
#include "random_stream.h"
#include "scene_factory.h"
#include "shearcell/disc_state.h"
#include "worker_team.h"

namespace shearcell {
namespace {

/// n discs on a jittered square grid of spacing 2, in random order, each with its own
/// radius, velocity and spin.
DiscState shuffled_grid(int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), speed(-1, 1);
  std::vector<std::pair<double, double>> sites;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b)
      sites.emplace_back(2.0 * a + 1 + jitter(rng), 2.0 * b + 1 + jitter(rng));
  std::shuffle(sites.begin(), sites.end(), rng);
  DiscState d;
  for (const auto& [x, y] : sites) {
    const std::size_t i = d.add(x, y, 0.5 + 0.4 * std::abs(jitter(rng)), 1.0, DiscKind::free);
    d.vx[i] = speed(rng);
    d.vy[i] = speed(rng);
    d.omega[i] = speed(rng);
  }
  return d;
}

double median_step(const DiscState& d) {  // median distance between discs i and i+1
  std::vector<double> step;
  for (std::size_t i = 0; i + 1 < d.size(); ++i)
    step.push_back(std::hypot(d.x[i + 1] - d.x[i], d.y[i + 1] - d.y[i]));
  std::nth_element(step.begin(), step.begin() + static_cast<std::ptrdiff_t>(step.size() / 2),
                   step.end());
  return step[step.size() / 2];
}

/// Of the pairs of grid neighbours (closer than 3), the fraction whose numbers differ by
/// more than a quarter of the discs: for two threads, the contacts that cross shares.
double far_numbered_neighbours(const DiscState& d) {
  std::size_t near = 0, far = 0;
  const auto n = static_cast<std::ptrdiff_t>(d.size());
  for (std::ptrdiff_t i = 0; i < n; ++i)
    for (std::ptrdiff_t j = i + 1; j < n; ++j) {
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      if (std::hypot(d.x[a] - d.x[b], d.y[a] - d.y[b]) >= 3) continue;
      ++near;
      far += j - i > n / 4;
    }
  return double(far) / double(near);
}

TEST(DiscNumbering, EveryArrayMovesWithItsDiscAndIdsBecomeRows) {
  DiscState d = shuffled_grid(20, 1);
  // Each disc's values, keyed by its position (all distinct on a jittered grid).
  std::map<std::pair<double, double>, std::vector<double>> before;
  for (std::size_t i = 0; i < d.size(); ++i)
    before[{d.x[i], d.y[i]}] = {d.radius[i],      d.mass[i], d.inertia[i], d.inv_mass[i],
                                d.inv_inertia[i], d.vx[i],   d.vy[i],      d.omega[i]};
  d.renumber_along_z_curve(d.size(), 2.0, 0.0);
  ASSERT_EQ(d.size(), before.size());
  std::map<std::pair<double, double>, int> seen;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const auto key = std::make_pair(d.x[k], d.y[k]);
    ASSERT_TRUE(before.count(key)) << "disc " << k << " is not one of the packing's";
    EXPECT_EQ(++seen[key], 1) << "disc " << k << " appears twice";
    const std::vector<double> now = {d.radius[k],      d.mass[k], d.inertia[k], d.inv_mass[k],
                                     d.inv_inertia[k], d.vx[k],   d.vy[k],      d.omega[k]};
    EXPECT_EQ(now, before[key]) << "disc " << k << " did not carry its own values";
    EXPECT_EQ(d.id[k], static_cast<std::int64_t>(k));
  }
}

TEST(DiscNumbering, NeighboursGetNearNumbers) {
  DiscState d = shuffled_grid(40, 2);  // 1600 discs in a square of side 80
  const double step_before = median_step(d), far_before = far_numbered_neighbours(d);
  d.renumber_along_z_curve(d.size(), 2.0, 0.0);
  const double step_after = median_step(d), far_after = far_numbered_neighbours(d);
  // At random, consecutive discs are about half the square apart and a neighbour's number
  // is more than N/4 away for (3/4)^2 of the pairs; along a Z-curve, consecutive discs
  // are mostly grid neighbours, and only pairs across the curve's largest seams are far.
  EXPECT_GT(step_before, 20.0);
  EXPECT_GT(far_before, 0.4);
  EXPECT_LT(step_after, 3.0);
  EXPECT_LT(far_after, 0.1);
}

// What the automatic thread count reads (auto_thread_count): the listed pairs that two or
// four threads' shares would cut, in random order and along the curve.
TEST(DiscNumbering, AlongTheCurveFewListedPairsCrossBetweenThreadsShares) {
  DiscState d = shuffled_grid(64, 4);  // 4096 discs in a periodic square of side 128
  CellGeometry geom;
  geom.lx = geom.ly = 128;
  NeighborList list;
  list.build(d, geom, 1.5, false);
  ASSERT_GT(list.size(), d.size());
  // At random, a pair's discs fall in different halves half the time, in different
  // quarters three times in four.
  EXPECT_NEAR(list.crossing_share(d.size(), 2), 0.5, 0.05);
  EXPECT_NEAR(list.crossing_share(d.size(), 4), 0.75, 0.05);
  EXPECT_EQ(auto_thread_count(1 << 20, list.crossing_share(d.size(), 2)), 1)
      << "a team for a packing in random order";
  d.renumber_along_z_curve(d.size(), 2.0, 0.0);
  list.build(d, geom, 1.5, false);
  // Along the curve a half is a compact region: the pairs across its edges (about 2 x 128
  // sites' worth, with the periodic seam) of some 2 x 4096.
  EXPECT_LT(list.crossing_share(d.size(), 2), 0.05);
  EXPECT_LT(list.crossing_share(d.size(), 4), kMaxCrossingShare * 2);
  EXPECT_EQ(list.crossing_share(d.size(), 1), 0.0);
}

TEST(DiscNumbering, OnlyTheFrontIsRenumbered) {
  DiscState d = shuffled_grid(10, 3);
  const std::size_t front = 60;
  const std::vector<double> tail_x(d.x.begin() + front, d.x.end());
  d.renumber_along_z_curve(front, 2.0, 0.0);
  EXPECT_EQ(std::vector<double>(d.x.begin() + front, d.x.end()), tail_x);
  for (std::size_t k = front; k < d.size(); ++k) EXPECT_EQ(d.id[k], static_cast<std::int64_t>(k));
}

TEST(DiscNumbering, AGeneratedPackingIsNumberedAlongTheCurve) {
  Scene s;
  s.seed = 5;
  s.particles.count = 1024;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.boundary.type = BoundaryType::lees_edwards;
  s.contact = testing::hertz(1e4, 50);
  RandomStream random(s.seed);
  const GeneratedPacking p = generate_packing(s, random);
  ASSERT_FALSE(p.failure);
  // The dilute start: consecutive discs within a few diameters, in a cell tens across.
  EXPECT_LT(median_step(p.discs), 0.1 * std::min(p.cell.lx, p.cell.ly));
  for (std::size_t k = 0; k < p.discs.size(); ++k)
    EXPECT_EQ(p.discs.id[k], static_cast<std::int64_t>(k));
}

}  // namespace
}  // namespace shearcell
