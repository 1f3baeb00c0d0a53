// BlockSums: the per-disc sums a team's threads add in the order of one thread.
#include "disc_block_sums.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace shearcell {
namespace {

std::vector<double> terms(std::size_t n) {
  std::vector<double> t(n);
  // Magnitudes over 12 decades, so that another order of addition gives other bits.
  for (std::size_t i = 0; i < n; ++i)
    t[i] = std::pow(10.0, double(i % 13) - 6) * (1 + 1e-3 * double(i));
  return t;
}

double sum_cut_at(const std::vector<double>& t, std::size_t summed_end,
                  const std::vector<std::size_t>& cuts) {
  BlockSums<1> sums;
  sums.size_for(t.size());
  std::size_t begin = 0;
  for (std::size_t end : cuts) {
    sums.add(begin, end, summed_end, [&](std::size_t i) { return std::array<double, 1>{t[i]}; });
    begin = end;
  }
  return sums.total()[0];
}

TEST(BlockSums, TheSameBitsHoweverTheDiscsAreCutOnBlockBoundaries) {
  const std::size_t n = 37 * kSumBlock + 5;
  const auto t = terms(n);
  const double whole = sum_cut_at(t, n, {n});
  EXPECT_EQ(sum_cut_at(t, n, {kSumBlock * 3, n}), whole);
  EXPECT_EQ(sum_cut_at(t, n, {kSumBlock, kSumBlock * 20, kSumBlock * 21, n}), whole);
  EXPECT_EQ(sum_cut_at(t, n, {0, kSumBlock * 37, n}), whole) << "empty shares";
  // The same as a plain sum up to rounding, and not a sum of the terms in another order
  // that happens to agree: reversed, the plain sum differs in its last bits.
  double plain = 0, reversed = 0;
  for (double v : t) plain += v;
  for (auto it = t.rbegin(); it != t.rend(); ++it) reversed += *it;
  EXPECT_NEAR(whole, plain, 1e-14 * plain);
  EXPECT_NE(plain, reversed) << "the terms do not test the order";
}

TEST(BlockSums, OnlyTheDiscsBelowTheSummedEndCount) {
  const std::size_t n = 10 * kSumBlock;
  const std::vector<double> ones(n, 1.0);
  const std::size_t free = 4 * kSumBlock + 3;  // the wall discs follow the free ones
  EXPECT_EQ(sum_cut_at(ones, free, {n}), double(free));
  EXPECT_EQ(sum_cut_at(ones, free, {5 * kSumBlock, n}), double(free));
}

TEST(BlockSums, BoundariesAreBlockMultiplesWithinTheDiscs) {
  EXPECT_EQ(nearest_block_boundary(0, 100), 0u);
  EXPECT_EQ(nearest_block_boundary(kSumBlock / 2 - 1, 1000), 0u);
  EXPECT_EQ(nearest_block_boundary(kSumBlock / 2, 1000), kSumBlock);
  EXPECT_EQ(nearest_block_boundary(3 * kSumBlock + 1, 1000), 3 * kSumBlock);
  EXPECT_EQ(nearest_block_boundary(990, 991), 991u) << "never past the last disc";
}

}  // namespace
}  // namespace shearcell
