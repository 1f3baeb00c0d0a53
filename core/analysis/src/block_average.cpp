#include "shearcell/analysis/block_average.h"

#include <cmath>
#include <limits>
#include <vector>

namespace shearcell::analysis {

BlockAverage block_average(std::span<const double> series) {
  BlockAverage out;
  const std::size_t n = series.size();
  out.samples = static_cast<std::int64_t>(n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n == 0) {
    out.mean = out.stddev = out.sem = out.sem_naive = nan;
    return out;
  }
  double sum = 0;
  for (double v : series) sum += v;
  out.mean = sum / static_cast<double>(n);
  if (n < 2) {
    out.stddev = out.sem = out.sem_naive = nan;
    return out;
  }
  // Two-pass variance: the series may sit far from zero (e.g. p ~ 1 with tiny noise).
  double ss = 0;
  for (double v : series) ss += (v - out.mean) * (v - out.mean);
  out.stddev = std::sqrt(ss / static_cast<double>(n - 1));
  out.sem_naive = out.stddev / std::sqrt(static_cast<double>(n));

  std::vector<double> data(series.begin(), series.end());
  std::vector<double> sems;  // sems[m]: estimate at block size 2^m
  while (data.size() >= 2) {
    const double m = static_cast<double>(data.size());
    double bm = 0;
    for (double v : data) bm += v;
    bm /= m;
    double c0 = 0;
    for (double v : data) c0 += (v - bm) * (v - bm);
    c0 /= m;
    sems.push_back(std::sqrt(c0 / (m - 1)));
    std::vector<double> next(data.size() / 2);
    for (std::size_t k = 0; k < next.size(); ++k) next[k] = 0.5 * (data[2 * k] + data[2 * k + 1]);
    data = std::move(next);
  }

  // Levels with fewer than 4 blocks are too noisy to be a plateau.
  const double nd = static_cast<double>(n);
  int last_usable = 0;
  for (std::size_t m = 0; m < sems.size(); ++m) {
    if ((n >> m) >= 4) last_usable = static_cast<int>(m);
  }
  const double sem0 = sems[0];
  int chosen = -1;
  if (sem0 > 0) {
    for (int m = 0; m <= last_usable; ++m) {
      const double b = std::ldexp(1.0, m);
      const double ratio = sems[static_cast<std::size_t>(m)] / sem0;
      if (b * b * b > 2.0 * nd * ratio * ratio * ratio * ratio) {
        chosen = m;
        break;
      }
    }
  } else {
    chosen = 0;  // a constant series: no spread at any level
  }
  if (chosen >= 0) {
    out.plateau = true;
    out.level = chosen;
    out.sem = sems[static_cast<std::size_t>(chosen)];
  } else {
    // Correlated over the whole series: the largest usable estimate is the honest bound.
    out.plateau = false;
    for (int m = 0; m <= last_usable; ++m) {
      if (sems[static_cast<std::size_t>(m)] >= out.sem) {
        out.sem = sems[static_cast<std::size_t>(m)];
        out.level = m;
      }
    }
  }
  out.inefficiency = out.sem_naive > 0 ? (out.sem * out.sem) / (out.sem_naive * out.sem_naive) : 1;
  if (out.inefficiency < 1) out.inefficiency = 1;
  return out;
}

}  // namespace shearcell::analysis
