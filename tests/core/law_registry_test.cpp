// The contact-law table: a law registered in a table is dispatched to by its model, its
// force pass computes its formula, and a model no table lists gets no pass. The toy law
// below is registered the way docs/architecture.md describes (its header's content,
// then its type in a table), without touching the engine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "force_pass_loops.h"
#include "laws/normal_laws.h"

namespace shearcell {
namespace {

/// A toy law: f_n = k h^2 - gamma m_ij v_n (no tension), U = k h^3 / 3.
struct QuadraticNormal {
  static constexpr NormalModel model = static_cast<NormalModel>(42);
  static constexpr const char* name = "quadratic";
  static constexpr bool stiffness_needs_overlap = true;
  double k = 0, gamma = 0;
  static QuadraticNormal from(const NormalLaw& block) { return {block.stiffness, block.damping}; }
  double elastic(double h, double /*r_ij*/) const { return k * h * h; }
  double energy(double h, double /*r_ij*/) const { return k * h * h * h / 3; }
  double overlap_of_force(double force, double /*r_ij*/) const { return std::sqrt(force / k); }
  double stiffness_at(double h, double /*r_ij*/) const { return 2 * k * h; }
};

using ToyLaws = laws::NormalLawList<laws::HertzNormal, laws::LinearNormal, QuadraticNormal>;

const char* name_in_toy_table(NormalModel m) {
  return ToyLaws::visit(m, [](auto law) { return decltype(law)::name; });
}

TEST(LawRegistry, TheTableDispatchesEveryRegisteredModelByItsName) {
  EXPECT_STREQ(name_in_toy_table(NormalModel::hertz), "hertz");
  EXPECT_STREQ(name_in_toy_table(NormalModel::linear), "linear");
  EXPECT_STREQ(name_in_toy_table(QuadraticNormal::model), "quadratic");
  EXPECT_EQ(name_in_toy_table(static_cast<NormalModel>(7)), nullptr);
  // The scene's names come from the engine's table.
  EXPECT_STREQ(to_string(NormalModel::linear), "linear");
  EXPECT_STREQ(to_string(QuadraticNormal::model), "unregistered");
}

/// Two discs of radius 0.5 at rest, their centres 1 - h apart along x.
struct OverlappingPair {
  DiscState d;
  NeighborList list;
  CellGeometry geom{20, 20, true, 0, 0};
  explicit OverlappingPair(double h) {
    d.add(10.0, 10.0, 0.5, 1.0, DiscKind::free);
    d.add(11.0 - h, 10.0, 0.5, 1.0, DiscKind::free);
    list.build(d, geom, 0.2, false);
  }
};

TEST(LawRegistry, ARegisteredToyLawGetsItsOwnForcePass) {
  LawParameters laws;
  laws.normal = {QuadraticNormal::model, 1e4, 0.0};
  const double h = 0.01;
  OverlappingPair pair(h);
  const ForcePassFn pass = select_force_pass_in<ToyLaws>(laws, PassMode::record);
  ASSERT_NE(pass, nullptr);
  PassTally tally;
  tally.list_forces = true;
  pass(pair.d, pair.list, pair.geom, laws, 1e-4, tally, nullptr);
  // n points from j to i: disc 0 is pushed to -x, disc 1 to +x, by k h^2.
  EXPECT_NEAR(pair.d.fx[0], -1e4 * h * h, 1e-9);
  EXPECT_NEAR(pair.d.fx[1], 1e4 * h * h, 1e-9);
  EXPECT_EQ(pair.d.fy[0], 0.0);
  ASSERT_EQ(tally.forces.size(), 1u);
  EXPECT_NEAR(tally.forces[0].normal_force, 1e4 * h * h, 1e-9);
  ASSERT_EQ(tally.contacts.size(), 1u);
  EXPECT_EQ(tally.contacts[0].i + tally.contacts[0].j, 1);
  EXPECT_NEAR(contact_elastic_energy_in<ToyLaws>(pair.d, pair.list, pair.geom, laws),
              1e4 * h * h * h / 3, 1e-12);
  // The same pair under the linear law of the same table: k h, so the dispatch is by model.
  laws.normal.model = NormalModel::linear;
  OverlappingPair again(h);
  select_force_pass_in<ToyLaws>(laws, PassMode::forces)(again.d, again.list, again.geom, laws, 1e-4,
                                                        tally, nullptr);
  EXPECT_NEAR(again.d.fx[1], 1e4 * h, 1e-9);
}

TEST(LawRegistry, AModelNoTableListsGetsNoPass) {
  LawParameters laws;
  laws.normal = {QuadraticNormal::model, 1e4, 0.0};
  EXPECT_EQ(select_force_pass(laws, PassMode::forces), nullptr);  // the engine's table
  laws.normal.model = NormalModel::hertz;
  EXPECT_NE(select_force_pass(laws, PassMode::forces), nullptr);
}

}  // namespace
}  // namespace shearcell
