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

TEST(StudentT, TwoSidedPValuesMatchTheTables) {
  // Two-sided 5% and 1% points of Student's t (any statistics table).
  EXPECT_NEAR(student_t_two_sided_p(12.706, 1), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided_p(4.303, 2), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided_p(2.571, 5), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided_p(2.306, 8), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided_p(3.355, 8), 0.01, 1e-4);
  EXPECT_NEAR(student_t_two_sided_p(2.845, 20), 0.01, 1e-4);
  EXPECT_DOUBLE_EQ(student_t_two_sided_p(0.0, 6), 1.0);
  EXPECT_NEAR(student_t_two_sided_p(-2.306, 8), 0.05, 1e-4);
}

TEST(CriticalStateDetector, PureTrendIsNotCritical) {
  SyntheticSeries s{flat_e, [](double x) { return 1.0 + 0.5 * x; }, flat_q, 0.005, 0.5};
  const auto rec = synthetic_records(s, 500, 1.0, 11);
  const CriticalStateWindow w = detect_critical_state(rec, 1.0);
  EXPECT_FALSE(w.reached);
  EXPECT_NE(w.reason.find("p rises"), std::string::npos) << w.reason;
  EXPECT_EQ(w.reason.find("void_ratio"), std::string::npos) << w.reason;
  // The detector's numbers for the shortest window: every series, p failing.
  ASSERT_EQ(w.tests.size(), 3u);
  EXPECT_EQ(w.tests[1].observable, "p");
  EXPECT_FALSE(w.tests[1].passed);
  EXPECT_NEAR(w.tests[1].slope, 0.5, 5 * w.tests[1].slope_error);
  EXPECT_LT(w.tests[1].slope_p, w.alpha);
}

TEST(CriticalStateDetector, NoiseFreeTrendIsNotCritical) {
  SyntheticSeries s{[](double x) { return 0.3 - 0.05 * x; }, flat_p, flat_q, 0.0, 0.0};
  const auto rec = synthetic_records(s, 100, 0.5, 1);
  const CriticalStateWindow w = detect_critical_state(rec, 0.5);
  EXPECT_FALSE(w.reached);
  EXPECT_NE(w.reason.find("void_ratio falls"), std::string::npos) << w.reason;
}

TEST(CriticalStateDetector, DetectsADriftOfStatedSize) {
  // One window (the whole series): 500 independent records, a linear drift of 1.5 sigma
  // over it, i.e. 33 standard errors of the window mean. README: detected in > 99%.
  CriticalStateOptions one_window;
  one_window.min_window_strain = 0.99;
  int detected = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    SyntheticSeries s{flat_e, [](double x) { return 1.0 + 0.015 * x; }, flat_q, 0.01, 0.0};
    const auto rec = synthetic_records(s, 500, 1.0, 300 + seed);
    detected += !detect_critical_state(rec, 1.0, one_window).reached;
  }
  EXPECT_GE(detected, 19);
}

TEST(CriticalStateDetector, AcceptsAStationaryCorrelatedSeriesOnItsWholeLength) {
  // AR(1) with phi = 0.9 (inefficiency 19 records): blocks of independent length keep the
  // test honest. Flat from the start, so the window is the whole run.
  SyntheticSeries s{flat_e, flat_p, flat_q, 0.01, 0.9};
  int reached = 0, whole = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const auto rec = synthetic_records(s, 2000, 2.0, 500 + seed);
    const CriticalStateWindow w = detect_critical_state(rec, 2.0);
    reached += w.reached;
    whole += w.reached && w.strain_begin < 0.2;
  }
  EXPECT_GE(reached, 19);
  EXPECT_GE(whole, 18);
}

TEST(CriticalStateDetector, SlowDriftWithinTheNoiseIsJudgedOnTheWholePlateau) {
  // The mu_c = 0 run in miniature: a fast transient to strain ~0.15, then a
  // plateau whose e drifts by a tenth of its noise over the rest of the run. The verdict
  // must cover the plateau, not the last tenth of the strain.
  SyntheticSeries s{[](double x) { return 0.27 + 0.03 * std::exp(-x / 0.03) - 0.0005 * x; },
                    [](double x) { return 1.0 - 0.3 * std::exp(-x / 0.03); },
                    [](double x) { return 0.31 - 0.2 * std::exp(-x / 0.03); }, 0.005, 0.8};
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const auto rec = synthetic_records(s, 500, 1.0, seed);
    const CriticalStateWindow w = detect_critical_state(rec, 1.0);
    ASSERT_TRUE(w.reached) << "seed " << seed << ": " << w.reason;
    EXPECT_LT(w.strain_begin, 0.35) << "seed " << seed;
    EXPECT_GT(w.strain_begin, 0.02) << "seed " << seed << ": the transient is in the window";
    EXPECT_GE(w.records, 300);
  }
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
    EXPECT_GE(w.strain_begin, onset - 0.08) << "seed " << seed << ": window includes the ramp";
    EXPECT_LE(w.strain_begin, onset + 0.1) << "seed " << seed;
    EXPECT_DOUBLE_EQ(w.strain_end, 1.0);
    EXPECT_EQ(w.records, 1000 - w.begin_index);
    EXPECT_DOUBLE_EQ(rec[static_cast<std::size_t>(w.begin_index)].strain, w.strain_begin);
    ASSERT_EQ(w.tests.size(), 3u);
    for (const StationarityTest& t : w.tests) EXPECT_TRUE(t.passed) << t.observable;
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
  EXPECT_LT(w.strain_begin, 0.45);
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
  EXPECT_GE(reached, seeds - 1);
  EXPECT_GE(covered, reached - 1);  // the 3-SEM bar covers the truth
  EXPECT_GE(early, 17);             // flat from the start: the window is the whole run
}

TEST(CriticalStateDetector, ShortRunsSayWhy) {
  SyntheticSeries s{flat_e, flat_p, flat_q, 0.01, 0.0};
  const auto few = synthetic_records(s, 10, 1.0, 1);
  const CriticalStateWindow w1 = detect_critical_state(few, 1.0);
  EXPECT_FALSE(w1.reached);
  EXPECT_NE(w1.reason.find("only 10 shear records"), std::string::npos) << w1.reason;

  const auto short_run = synthetic_records(s, 100, 0.2, 1);
  const CriticalStateWindow w2 = detect_critical_state(short_run, 0.2);
  EXPECT_FALSE(w2.reached);
  EXPECT_NE(w2.reason.find("sheared strain 0.2 is too short"), std::string::npos) << w2.reason;
  EXPECT_NE(w2.reason.find("at least 0.3"), std::string::npos) << w2.reason;

  const CriticalStateWindow w3 = detect_critical_state({}, 0.0);
  EXPECT_FALSE(w3.reached);
  EXPECT_EQ(w3.reason, "no shear records yet");
}

TEST(CriticalStateDetector, TheWindowStartsAfterTheLoadingRampHasRisen) {
  // As the 1024-disc runs stopped by until: critical_state at strain 0.3: q/p rises
  // from 0.05 to its level 0.4 within 0.03 of strain, then noise of 0.06 (phi 0.8), one
  // record per 0.004. The ramp is too short for the tests to see, so the earliest passing
  // window used to start at the first record (q/p = 0.06), 8 ramp records in the mean.
  SyntheticSeries s{flat_e, flat_p,
                    [](double x) { return x < 0.03 ? 0.05 + 0.35 * x / 0.03 : 0.4; }, 0.06, 0.8};
  int reached = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const auto rec = synthetic_records(s, 80, 0.32, 700 + seed);
    const CriticalStateWindow w = detect_critical_state(rec, 0.32);
    if (!w.reached) continue;
    ++reached;
    // The rule's level, 0.4 - 3 x 0.06, is crossed noise-free at strain 0.015; a noisy
    // record may cross it one record (0.004) early, none of the ramp's low half may.
    EXPECT_GE(w.strain_begin, 0.012) << "seed " << seed << ": the window starts on the ramp";
  }
  EXPECT_GE(reached, 5);  // the rule moves the start; it does not refuse short runs
}

TEST(CriticalStateDetector, ARampThatEndsAfterTheLatestStartLeavesNoWindowYet) {
  // As the 1024-disc walls runs stopped by until.critical_state: a record every 0.004 of
  // strain from the unsheared packing (q/p 0.06) at strain 0, q/p at its level 0.38 from
  // the next record on, scatter 0.046. At strain 0.3 the only start of a 0.3 window is the
  // packing itself: no window yet. One more record and the window starts after it.
  SyntheticSeries s{flat_e, flat_p, [](double) { return 0.38; }, 0.046, 0.5};
  int reached = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    auto rec = synthetic_records(s, 77, 0.308, 900 + seed);
    for (std::size_t k = 0; k < rec.size(); ++k) rec[k].strain = 0.004 * static_cast<double>(k);
    rec.front().q_over_p = 0.06;
    const std::vector<ObservableRecord> at_03(rec.begin(), rec.end() - 1);  // to strain 0.3
    const CriticalStateWindow early = detect_critical_state(at_03, 0.3);
    EXPECT_FALSE(early.reached) << "seed " << seed << ": a window from the unsheared packing";
    EXPECT_NE(early.reason.find("loading ramp"), std::string::npos) << early.reason;
    const CriticalStateWindow later = detect_critical_state(rec, 0.304);
    reached += later.reached;
    if (later.reached) {
      EXPECT_GE(later.begin_index, 1) << "seed " << seed;
    }
  }
  EXPECT_GE(reached, 5);  // not refused for good: the window comes with the next record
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
