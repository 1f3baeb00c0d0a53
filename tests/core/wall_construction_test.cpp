// The glued wall rows (physics.md "Contact geometry", scene option boundary.wall_discs):
// each wall is one row of touching discs that closes over the periodic length L_x.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

Scene walls_scene(WallDiscs wall_discs) {
  Scene s;
  s.seed = 3;
  s.particles.count = 200;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.boundary.type = BoundaryType::walls;
  s.boundary.confining_pressure = 1.0;
  s.boundary.wall_discs = wall_discs;
  s.contact = testing::hertz(1e4, 50);
  Stage run;
  run.kind = StageKind::run;
  run.steps = 1;
  s.protocol = {run};
  s.integration.dt_fraction = 0.02;
  return s;
}

struct Row {
  std::vector<double> x, r;
  double y = 0;
};

Row row_of(const DiscState& d, DiscKind kind) {
  Row row;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.kind[i] == kind) {
      row.x.push_back(d.x[i]);
      row.r.push_back(d.radius[i]);
      row.y = d.y[i];
    }
  return row;
}

void expect_closed_touching_row(const Row& row, double lx) {
  ASSERT_GE(row.x.size(), 4u);
  double length = 0;
  for (double r : row.r) length += 2 * r;
  EXPECT_NEAR(length, lx, 1e-9 * lx);
  for (std::size_t k = 0; k + 1 < row.x.size(); ++k)  // neighbours touch, none overlap
    EXPECT_NEAR(row.x[k + 1] - row.x[k], row.r[k] + row.r[k + 1], 1e-9);
  // ... and the last touches the first across the periodic boundary.
  EXPECT_NEAR(row.x.front() + lx - row.x.back(), row.r.front() + row.r.back(), 1e-9);
}

TEST(WallConstruction, UniformRowsOfMeanRadiusDiscs) {
  Simulation sim(walls_scene(WallDiscs::uniform));
  ASSERT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  for (auto kind : {DiscKind::bottom_wall, DiscKind::top_wall}) {
    const Row row = row_of(sim.discs(), kind);
    expect_closed_touching_row(row, sim.cell().lx);
    EXPECT_EQ(*std::min_element(row.r.begin(), row.r.end()),
              *std::max_element(row.r.begin(), row.r.end()));
  }
}

TEST(WallConstruction, PolydisperseRowsHaveTheGrainsRadiiAndCloseOverLx) {
  Simulation sim(walls_scene(WallDiscs::polydisperse));
  ASSERT_FALSE(sim.setup_failure()) << sim.setup_failure()->message;
  const Row bottom = row_of(sim.discs(), DiscKind::bottom_wall);
  const Row top = row_of(sim.discs(), DiscKind::top_wall);
  expect_closed_touching_row(bottom, sim.cell().lx);
  expect_closed_touching_row(top, sim.cell().lx);
  // Radii drawn from [0.25, 1] (the top row is scaled by a factor near 1 to close).
  const auto [lo, hi] = std::minmax_element(bottom.r.begin(), bottom.r.end());
  EXPECT_GE(*lo, 0.25);
  EXPECT_LE(*hi, 1.0);
  EXPECT_GT(*hi / *lo, 1.5);  // a rough surface, not a uniform one
  // No grain overlaps a wall disc at the start.
  const DiscState& d = sim.discs();
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.kind[i] != DiscKind::free) continue;
    for (const Row* row : {&bottom, &top})
      for (std::size_t k = 0; k < row->x.size(); ++k) {
        double dx = std::abs(d.x[i] - row->x[k]);
        dx = std::min(dx, sim.cell().lx - dx);
        EXPECT_GE(std::hypot(dx, d.y[i] - row->y), d.radius[i] + row->r[k] - 1e-12);
      }
  }
}

/// The engine stores free discs first and the walls after (the hot loops run over ranges);
/// a packing that breaks the order is refused at setup, not run with the walls mixed in.
TEST(WallConstruction, APackingWithAWallDiscAmongTheFreeDiscsIsRefused) {
  const Scene scene = walls_scene(WallDiscs::uniform);
  Simulation made(scene);
  ASSERT_FALSE(made.setup_failure());
  const DiscState& d = made.discs();
  ASSERT_EQ(d.kind.front(), DiscKind::free);
  ASSERT_EQ(d.kind.back(), DiscKind::top_wall);
  Snapshot packing = made.snapshot();
  packing.discs.kind[3] = DiscKind::bottom_wall;
  Simulation mixed(scene, packing, true);
  ASSERT_TRUE(mixed.setup_failure());
  EXPECT_EQ(mixed.setup_failure()->kind, "invalid_scene");
  EXPECT_NE(mixed.setup_failure()->message.find("disc 4 is out of order"), std::string::npos)
      << mixed.setup_failure()->message;
  EXPECT_EQ(mixed.setup_failure()->disc, 4);
}

}  // namespace
}  // namespace shearcell
