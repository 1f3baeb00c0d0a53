#include "shearcell/analysis/critical_state_detector.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "shearcell/analysis/block_average.h"
#include "synthetic_run.h"

namespace shearcell::analysis {
namespace {

using testing::synthetic_records;
using testing::SyntheticSeries;

double flat_e(double) {
  return 0.2;
}
double flat_p(double) {
  return 1.0;
}
double flat_q(double) {
  return 0.3;
}

TEST(CriticalStateDetector, PureTrendIsNotCritical) {
  SyntheticSeries s{flat_e, [](double x) { return 1.0 + 0.5 * x; }, flat_q, 0.005, 0.5};
  const auto rec = synthetic_records(s, 500, 1.0, 11);
  const CriticalStateWindow w = detect_critical_state(rec, 1.0);
  EXPECT_FALSE(w.reached);
  EXPECT_NE(w.reason.find("p still rising"), std::string::npos) << w.reason;
  EXPECT_EQ(w.reason.find("e still"), std::string::npos) << w.reason;
}

TEST(CriticalStateDetector, NoiseFreeTrendIsNotCritical) {
  SyntheticSeries s{[](double x) { return 0.3 - 0.05 * x; }, flat_p, flat_q, 0.0, 0.0};
  const auto rec = synthetic_records(s, 100, 0.5, 1);
  const CriticalStateWindow w = detect_critical_state(rec, 0.5);
  EXPECT_FALSE(w.reached);
  EXPECT_NE(w.reason.find("e still falling"), std::string::npos) << w.reason;
}

TEST(CriticalStateDetector, PlateauAfterRampStartsNearTheOnset) {
  // e falls, p and q rise linearly up to strain 0.3, then all three are flat.
  const double onset = 0.3;
  auto ramp = [onset](double from, double to) {
    return [=](double x) { return x < onset ? from + (to - from) * x / onset : to; };
  };
  SyntheticSeries s{ramp(0.25, 0.2), ramp(0.8, 1.0), ramp(0.0, 0.3), 0.01, 0.5};
  for (std::uint64_t seed : {21u, 22u, 23u}) {
    const auto rec = synthetic_records(s, 1000, 1.0, seed);
    const CriticalStateWindow w = detect_critical_state(rec, 1.0);
    ASSERT_TRUE(w.reached) << w.reason;
    // Over seeds 21-30 the start falls in [0.266, 0.376]: a ramp tail shorter than the
    // noise can resolve may be included, and a chance trend may delay the start.
    EXPECT_GE(w.strain_begin, onset - 0.05) << "seed " << seed << ": window includes the ramp";
    EXPECT_LE(w.strain_begin, onset + 0.1) << "seed " << seed;
    EXPECT_DOUBLE_EQ(w.strain_end, 1.0);
    EXPECT_EQ(w.records, 1000 - w.begin_index);
    EXPECT_DOUBLE_EQ(rec[static_cast<std::size_t>(w.begin_index)].strain, w.strain_begin);
  }
}

TEST(CriticalStateDetector, ExponentialTransientEndsAfterSeveralDecayLengths) {
  // p = 1 - 0.2 exp(-x / 0.05), noise 0.005: the transient is below the noise of the
  // window's mean only after a few decay lengths, not at its start.
  SyntheticSeries s{flat_e, [](double x) { return 1.0 - 0.2 * std::exp(-x / 0.05); }, flat_q, 0.005,
                    0.3};
  const auto rec = synthetic_records(s, 800, 1.0, 5);
  const CriticalStateWindow w = detect_critical_state(rec, 1.0);
  ASSERT_TRUE(w.reached) << w.reason;
  EXPECT_GT(w.strain_begin, 0.1);
  EXPECT_LT(w.strain_begin, 0.4);
}

TEST(CriticalStateDetector, NoisyPlateauIsReachedAndItsMeanIsRight) {
  SyntheticSeries s{flat_e, flat_p, flat_q, 0.02, 0.8};  // strongly correlated noise
  int reached = 0;
  int covered = 0;
  int early = 0;
  const int seeds = 20;
  for (int seed = 0; seed < seeds; ++seed) {
    const auto rec = synthetic_records(s, 600, 1.0, 100 + static_cast<std::uint64_t>(seed));
    const CriticalStateWindow w = detect_critical_state(rec, 1.0);
    if (!w.reached) continue;
    ++reached;
    early += w.strain_begin < 0.1;
    std::vector<double> p;
    for (auto k = static_cast<std::size_t>(w.begin_index); k < rec.size(); ++k)
      p.push_back(rec[k].p);
    const Estimate e = block_average(p).estimate();
    if (std::abs(e.mean - 1.0) <= e.error) ++covered;
  }
  EXPECT_GE(reached, seeds - 2);    // a 3-sigma test on 3 series rarely calls noise a trend
  EXPECT_GE(covered, reached - 1);  // the 3-SEM bar covers the truth
  // Flat from the start, so the window should start at once; 17 of 20 seeds do. Ignoring
  // the correlation of the noise (tau ~ 9 here) calls noise a trend and leaves only ~10.
  EXPECT_GE(early, 15);
}

TEST(CriticalStateDetector, ShortRunsSayWhy) {
  SyntheticSeries s{flat_e, flat_p, flat_q, 0.01, 0.0};
  const auto few = synthetic_records(s, 10, 1.0, 1);
  const CriticalStateWindow w1 = detect_critical_state(few, 1.0);
  EXPECT_FALSE(w1.reached);
  EXPECT_NE(w1.reason.find("only 10 shear records"), std::string::npos) << w1.reason;

  const auto short_run = synthetic_records(s, 100, 0.02, 1);
  const CriticalStateWindow w2 = detect_critical_state(short_run, 0.02);
  EXPECT_FALSE(w2.reached);
  EXPECT_NE(w2.reason.find("sheared strain 0.02 is too short"), std::string::npos) << w2.reason;

  const CriticalStateWindow w3 = detect_critical_state({}, 0.0);
  EXPECT_FALSE(w3.reached);
  EXPECT_EQ(w3.reason, "no shear records yet");
}

TEST(CriticalStateDetector, WindowStraddlingAPeakIsRejected) {
  // q rises to a peak at 0.5 and falls back symmetrically: the whole run's slope is zero.
  SyntheticSeries s{flat_e, flat_p, [](double x) { return 0.3 + 0.1 * (1 - std::abs(2 * x - 1)); },
                    0.003, 0.3};
  const auto rec = synthetic_records(s, 400, 1.0, 9);
  const CriticalStateWindow w = detect_critical_state(rec, 1.0);
  EXPECT_FALSE(w.reached && w.strain_begin < 0.5) << w.reason;
}

}  // namespace
}  // namespace shearcell::analysis
