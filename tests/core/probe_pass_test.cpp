// A probe (the record of the current state behind outputs outside the schedule and
// measure()) measures what a record pass measures, to the bit, and writes nothing: not the
// discs' forces, not the springs it advances. And a record lists every contact's ends,
// its forces only when asked.
#include <gtest/gtest.h>

#include <cstring>

#include "force_pass.h"
#include "laws/law_set.h"
#include "scene_factory.h"

namespace shearcell {
namespace {

/// Four discs in a row, pressed together, sliding and spinning against each other, with
/// springs loaded by a few passes: every law has something to advance.
struct LoadedRow {
  DiscState d;
  NeighborList list;
  CellGeometry geom{20, 20, true, 0, 0};
  LawParameters laws;
  LoadedRow() {
    ContactModel model = testing::hertz(1e4, 0.5);
    model.tangential = testing::spring(1e4, 0.5, 0.5, 0.4);
    model.rolling = testing::spring(1e3, 0.5, 0.1, 0.08);
    laws = LawParameters::from(model);
    for (int k = 0; k < 4; ++k) {
      d.add(8.0 + 0.99 * k, 10.0, 0.5, 1.0, DiscKind::free);
      d.vy[static_cast<std::size_t>(k)] = 0.1 * (k % 2 ? 1 : -1);
      d.omega[static_cast<std::size_t>(k)] = 0.3 * k;
    }
    list.build(d, geom, 0.2, false);
    PassTally warm_up;
    for (int step = 0; step < 3; ++step)
      select_force_pass(laws, PassMode::forces)(d, list, geom, laws, 1e-3, warm_up, nullptr);
  }
};

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ProbePass, MeasuresWhatARecordPassMeasuresAndWritesNothing) {
  LoadedRow row;
  ASSERT_NE(row.list.springs.xi_t[0], 0.0) << "the warm-up loaded the springs";
  const DiscState discs_before = row.d;
  const PairSprings springs_before = row.list.springs;

  PassTally probed;
  probed.list_forces = true;
  select_probe_pass(row.laws)(row.d, row.list, row.geom, row.laws, 1e-3, probed);
  EXPECT_TRUE(same_bits(row.d.fx, discs_before.fx));
  EXPECT_TRUE(same_bits(row.d.torque, discs_before.torque));
  EXPECT_TRUE(same_bits(row.d.normal_sum, discs_before.normal_sum));
  EXPECT_TRUE(same_bits(row.list.springs.xi_t, springs_before.xi_t));
  EXPECT_TRUE(same_bits(row.list.springs.xi_r, springs_before.xi_r));

  PassTally recorded;
  recorded.list_forces = true;
  select_force_pass(row.laws, PassMode::record)(row.d, row.list, row.geom, row.laws, 1e-3, recorded,
                                                nullptr);
  EXPECT_FALSE(same_bits(row.list.springs.xi_t, springs_before.xi_t)) << "a record advances";
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      EXPECT_EQ(probed.virial[a][b], recorded.virial[a][b]);
      EXPECT_EQ(probed.fabric[a][b], recorded.fabric[a][b]);
    }
  EXPECT_EQ(probed.dissipated, recorded.dissipated);
  EXPECT_EQ(probed.max_overlap_ratio, recorded.max_overlap_ratio);
  EXPECT_EQ(probed.free_free, 3);
  ASSERT_EQ(probed.forces.size(), recorded.forces.size());
  for (std::size_t c = 0; c < probed.forces.size(); ++c) {
    EXPECT_EQ(probed.forces[c].normal_force, recorded.forces[c].normal_force);
    EXPECT_EQ(probed.forces[c].tangential_force, recorded.forces[c].tangential_force);
    EXPECT_EQ(probed.forces[c].rolling_torque, recorded.forces[c].rolling_torque);
  }
}

TEST(ProbePass, ARecordListsTheEndsOfEveryContactAndItsForcesOnlyWhenAsked) {
  LoadedRow row;
  PassTally counted;  // list_forces is off by default
  select_probe_pass(row.laws)(row.d, row.list, row.geom, row.laws, 1e-3, counted);
  EXPECT_TRUE(counted.forces.empty());
  ASSERT_EQ(counted.contacts.size(), 3u);
  PassTally listed;
  listed.list_forces = true;
  select_probe_pass(row.laws)(row.d, row.list, row.geom, row.laws, 1e-3, listed);
  ASSERT_EQ(listed.forces.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(counted.contacts[c].i, listed.forces[c].i);
    EXPECT_EQ(counted.contacts[c].j, listed.forces[c].j);
    EXPECT_EQ(std::abs(counted.contacts[c].i - counted.contacts[c].j), 1)
        << "neighbours in the row";
  }
}

}  // namespace
}  // namespace shearcell
