// Per-output-step accumulators (histograms, profiles) kept by strain so that finish() can
// merge those inside a window found only later, in bounded memory: at most `capacity`
// chunks are kept; when one more would be needed, neighbouring chunks are merged pairwise
// and each chunk from then on takes twice as many items. The window's start is therefore
// resolved to one chunk, i.e. to (sheared strain) / (capacity / 2) at worst.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

namespace shearcell::analysis {

/// T: copyable, with void merge(const T&).
template <class T>
class StrainChunks {
 public:
  explicit StrainChunks(std::size_t capacity) : capacity_(capacity < 2 ? 2 : capacity) {}

  /// Items must come in order of non-decreasing strain.
  void add(double strain, T item) {
    if (!chunks_.empty() && chunks_.back().items < items_per_chunk_) {
      Chunk& last = chunks_.back();
      last.data.merge(item);
      last.strain_end = strain;
      ++last.items;
      return;
    }
    if (chunks_.size() == capacity_) coarsen();
    chunks_.push_back(Chunk{strain, strain, 1, std::move(item)});
  }

  /// Merges into `into` every chunk that starts at or after strain_begin.
  T merged_from(double strain_begin, T into) const {
    for (const Chunk& c : chunks_) {
      if (c.strain_begin >= strain_begin) into.merge(c.data);
    }
    return into;
  }

  std::size_t size() const { return chunks_.size(); }
  std::int64_t items_per_chunk() const { return items_per_chunk_; }

  struct Chunk {
    double strain_begin, strain_end;
    std::int64_t items;  ///< 1 .. items_per_chunk()
    T data;
  };
  const std::vector<Chunk>& chunks() const { return chunks_; }

  /// Replaces the contents by chunks() and items_per_chunk() of another instance (a
  /// checkpoint's), so that later add() calls continue exactly as they would have there.
  /// More chunks than the capacity are coarsened to fit. Throws std::invalid_argument
  /// when the chunks could not have been built by add().
  void restore(std::int64_t items_per_chunk, std::vector<Chunk> chunks) {
    if (items_per_chunk < 1) throw std::invalid_argument("items per chunk below 1");
    for (std::size_t k = 0; k < chunks.size(); ++k) {
      const Chunk& c = chunks[k];
      if (c.items < 1 || c.items > items_per_chunk)
        throw std::invalid_argument("chunk item count outside 1 .. items per chunk");
      if (!(c.strain_begin <= c.strain_end) ||
          (k > 0 && !(chunks[k - 1].strain_end <= c.strain_begin)))
        throw std::invalid_argument("chunk strains not in non-decreasing order");
    }
    chunks_ = std::move(chunks);
    items_per_chunk_ = items_per_chunk;
    while (chunks_.size() > capacity_) coarsen();
  }

 private:
  void coarsen() {
    std::vector<Chunk> merged;
    merged.reserve(chunks_.size() / 2 + 1);
    for (std::size_t k = 0; k < chunks_.size(); k += 2) {
      Chunk c = chunks_[k];
      if (k + 1 < chunks_.size()) {
        c.data.merge(chunks_[k + 1].data);
        c.strain_end = chunks_[k + 1].strain_end;
        c.items += chunks_[k + 1].items;
      }
      merged.push_back(std::move(c));
    }
    chunks_ = std::move(merged);
    items_per_chunk_ *= 2;
  }

  std::size_t capacity_;
  std::int64_t items_per_chunk_ = 1;
  std::vector<Chunk> chunks_;
};

}  // namespace shearcell::analysis
