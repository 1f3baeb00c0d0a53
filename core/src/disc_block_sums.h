// Sums over the free discs that one thread and a team's threads add in the same order, so
// that the thread count leaves the run's bits alone: each block of kSumBlock discs is
// summed in disc order by the thread that owns it, and the blocks' sums are added in block
// order. share_out cuts the threads' shares on block boundaries, so no block is split.
// Summed on the owners' threads, the terms are read where they were just written; read by
// one thread after the team's step, every other thread's discs crossed between the cores
// and slowed that thread's next loop over them 2.5 times (16384 discs, 2 threads).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace shearcell {

/// Small enough that the shares stay balanced and a test's 64 discs split between threads;
/// a million discs give 65536 partial sums per sum.
inline constexpr std::size_t kSumBlock = 16;

/// The nearest block boundary to `disc`, at most `discs`.
inline std::size_t nearest_block_boundary(std::size_t disc, std::size_t discs) {
  return std::min(discs, (disc + kSumBlock / 2) / kSumBlock * kSumBlock);
}

/// Terms sums of per-disc terms; term(i) gives the Terms values of disc i.
template <std::size_t Terms>
class BlockSums {
 public:
  using Values = std::array<double, Terms>;

  /// Sizes the blocks of `discs` discs, once before the threads add.
  void size_for(std::size_t discs) { blocks_.resize((discs + kSumBlock - 1) / kSumBlock); }

  /// Sums the blocks of the discs [begin, end) (begin on a block boundary, end on one or
  /// the last disc), over the discs below `summed_end` only (the free discs).
  template <class Term>
  void add(std::size_t begin, std::size_t end, std::size_t summed_end, Term&& term) {
    for (std::size_t block_begin = begin; block_begin < end; block_begin += kSumBlock) {
      Values sum{};
      const std::size_t block_end = std::min({block_begin + kSumBlock, end, summed_end});
      for (std::size_t i = block_begin; i < block_end; ++i) {
        const Values t = term(i);
        for (std::size_t k = 0; k < Terms; ++k) sum[k] += t[k];
      }
      blocks_[block_begin / kSumBlock] = sum;
    }
  }

  /// The blocks' sums added in block order.
  Values total() const {
    Values sum{};
    for (const Values& block : blocks_)
      for (std::size_t k = 0; k < Terms; ++k) sum[k] += block[k];
    return sum;
  }

 private:
  std::vector<Values> blocks_;
};

}  // namespace shearcell
