// False-alarm and detection rates of the critical-state detector (core/analysis README
// "Critical state"), on long synthetic series and, with --records, on a real run.
//
//   critical_state_false_alarms [--trials N] [--seed S] [--alpha A]
//   critical_state_false_alarms --records FILE [--from STRAIN]
//
// Synthetic: e, p, q/p as constants plus white or AR(1) noise, with and without a known
// linear trend. For a stationary series it counts how often the detector finds no
// critical state at all, and how often the window it finds misses more than a tenth of
// the series (both are false alarms: the series is stationary throughout). For a trend
// (on p only, stated as the change over the window in standard errors of the window mean,
// SEM = sigma sqrt(inefficiency / n)) it counts how often one window over the whole series
// is rejected.
//
// Real (--records): FILE holds one shear record per line, "strain void_ratio p q_over_p".
// From --from on (a strain where the run is judged stationary) the series is cut into
// consecutive windows of 0.3, 0.5 and 1.0 strain, and each is tested alone: the fraction
// rejected is the false-alarm rate on that run, if it is stationary there. It also prints
// where a shear stage with until.critical_state would have ended on this run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "shearcell/analysis/critical_state_detector.h"

namespace {

using shearcell::ObservableRecord;
using shearcell::analysis::CriticalStateOptions;
using shearcell::analysis::detect_critical_state;

struct Condition {
  const char* name;
  double phi;            ///< AR(1) coefficient of the noise
  double trend_in_sems;  ///< change of p over the series, in SEM of the series mean
};

std::vector<ObservableRecord> series(const Condition& c, int n, double strain,
                                     std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const double sigma = 0.01, innovation = sigma * std::sqrt(1 - c.phi * c.phi);
  const double inefficiency = (1 + c.phi) / (1 - c.phi);
  const double sem = sigma * std::sqrt(inefficiency / n);
  double ne = g(rng) * sigma, np = g(rng) * sigma, nq = g(rng) * sigma;  // stationary start
  std::vector<ObservableRecord> out(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    ne = c.phi * ne + innovation * g(rng);
    np = c.phi * np + innovation * g(rng);
    nq = c.phi * nq + innovation * g(rng);
    ObservableRecord& r = out[static_cast<std::size_t>(k)];
    r.stage = "shear";
    r.strain = strain * (k + 1) / n;
    r.void_ratio = 0.2 + ne;
    r.p = 1.0 + c.trend_in_sems * sem * (r.strain / strain - 0.5) + np;
    r.q_over_p = 0.3 + nq;
  }
  return out;
}

int synthetic(int trials, std::uint64_t seed, double alpha) {
  const int n = 2000;
  const double strain = 2.0;
  std::printf("alpha %.3g per test (9 tests), window >= %.2g strain\n", alpha,
              CriticalStateOptions{}.min_window_strain);
  std::printf("series: %d records over strain %.1f, sigma 0.01, %d trials each\n\n", n, strain,
              trials);
  std::printf("%-34s %14s %16s %16s\n", "condition", "no crit. state", "window < 90%",
              "one window rej.");
  const Condition conditions[] = {
      {"white, stationary", 0.0, 0},
      {"AR(1) phi=0.5, stationary", 0.5, 0},
      {"AR(1) phi=0.9, stationary", 0.9, 0},
      {"AR(1) phi=0.97, stationary", 0.97, 0},
      {"white, trend 10 SEM", 0.0, 10},
      {"white, trend 20 SEM", 0.0, 20},
      {"white, trend 33 SEM", 0.0, 33},
      {"white, trend 50 SEM", 0.0, 50},
      {"AR(1) phi=0.9, trend 20 SEM", 0.9, 20},
      {"AR(1) phi=0.9, trend 33 SEM", 0.9, 33},
      {"AR(1) phi=0.9, trend 50 SEM", 0.9, 50},
  };
  CriticalStateOptions options;
  options.alpha = alpha;
  CriticalStateOptions one_window = options;
  one_window.min_window_strain = strain * 0.99;
  std::mt19937_64 rng(seed);
  for (const Condition& c : conditions) {
    int none = 0, short_window = 0, rejected = 0;
    for (int t = 0; t < trials; ++t) {
      const auto rec = series(c, n, strain, rng);
      rejected += !detect_critical_state(rec, strain, one_window).reached;
      if (c.trend_in_sems != 0) continue;  // the full scan only for stationary series
      const auto w = detect_critical_state(rec, strain, options);
      none += !w.reached;
      short_window += w.reached && static_cast<double>(w.records) < 0.9 * n;
    }
    const double tr = trials;
    if (c.trend_in_sems == 0) {
      std::printf("%-34s %13.1f%% %15.1f%% %15.1f%%\n", c.name, 100 * none / tr,
                  100 * short_window / tr, 100 * rejected / tr);
    } else {
      std::printf("%-34s %14s %16s %15.1f%%\n", c.name, "-", "-", 100 * rejected / tr);
    }
  }
  return 0;
}

int real(const char* path, double from) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path);
    return 2;
  }
  std::vector<ObservableRecord> all;
  ObservableRecord r;
  r.stage = "shear";
  while (in >> r.strain >> r.void_ratio >> r.p >> r.q_over_p) all.push_back(r);
  std::vector<ObservableRecord> plateau;
  for (const auto& x : all)
    if (x.strain >= from) plateau.push_back(x);
  if (plateau.size() < 40) {
    std::fprintf(stderr, "%s: only %zu records from strain %g\n", path, plateau.size(), from);
    return 2;
  }
  const double sheared = all.back().strain - all.front().strain;
  const auto full = detect_critical_state(all, sheared);
  std::printf("%s: %zu records to strain %.3g; whole run: %s\n  %s\n", path, all.size(),
              all.back().strain, full.reached ? "reached" : "not reached", full.reason.c_str());
  for (const auto& t : full.tests) {
    std::printf(
        "  %-10s sigma %.3g, inefficiency %.1f over %lld records: slope %+.3g +- %.2g "
        "(p %.2g), halves %+.3g +- %.2g (p %.2g)\n",
        t.observable.c_str(), t.sigma, t.inefficiency, static_cast<long long>(t.reference_records),
        t.slope, t.slope_error, t.slope_p, t.half_difference, t.half_difference_error, t.half_p);
  }
  // What a stage with until.critical_state would have done: the first record at which
  // the detector, given the records so far, accepts a window.
  for (std::size_t k = 1; k <= all.size(); ++k) {
    const std::span<const ObservableRecord> so_far(all.data(), k);
    const auto w = detect_critical_state(so_far, all[k - 1].strain - all.front().strain);
    if (w.reached) {
      std::printf(
          "with until.critical_state the shear would end at strain %.3g (window %.3g-%.3g)\n",
          all[k - 1].strain, w.strain_begin, w.strain_end);
      break;
    }
    if (k == all.size()) std::printf("with until.critical_state the shear would reach its cap\n");
  }
  std::printf("windows from strain %.3g on, each tested alone:\n", from);
  for (double width : {0.3, 0.5, 1.0}) {
    int windows = 0, rejected = 0, undecided = 0;
    std::size_t begin = 0;
    while (begin < plateau.size()) {
      std::size_t end = begin;
      while (end < plateau.size() && plateau[end].strain - plateau[begin].strain < width) ++end;
      if (end >= plateau.size()) break;
      std::vector<ObservableRecord> w(plateau.begin() + static_cast<long>(begin),
                                      plateau.begin() + static_cast<long>(end) + 1);
      CriticalStateOptions o;
      o.min_window_strain = width * 0.999;
      o.max_candidates = 2;
      const auto verdict = detect_critical_state(w, width, o);
      ++windows;
      bool judged = true;
      for (const auto& t : verdict.tests) judged = judged && !std::isnan(t.slope_p);
      if (!verdict.reached) (judged ? rejected : undecided) += 1;
      begin = end + 1;
    }
    std::printf("  width %.1f: %d windows, %d rejected, %d too correlated to judge\n", width,
                windows, rejected, undecided);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 200;
  std::uint64_t seed = 1;
  const char* records = nullptr;
  double from = 0.3;
  double alpha = CriticalStateOptions{}.alpha;
  for (int k = 1; k < argc; ++k) {
    const bool more = k + 1 < argc;
    if (!std::strcmp(argv[k], "--trials") && more) {
      trials = std::atoi(argv[++k]);
    } else if (!std::strcmp(argv[k], "--seed") && more) {
      seed = std::strtoull(argv[++k], nullptr, 10);
    } else if (!std::strcmp(argv[k], "--records") && more) {
      records = argv[++k];
    } else if (!std::strcmp(argv[k], "--alpha") && more) {
      alpha = std::atof(argv[++k]);
    } else if (!std::strcmp(argv[k], "--from") && more) {
      from = std::atof(argv[++k]);
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--trials N] [--seed S] [--alpha A] | --records FILE [--from STRAIN]\n",
          argv[0]);
      return 2;
    }
  }
  return records ? real(records, from) : synthetic(std::max(trials, 1), seed, alpha);
}
