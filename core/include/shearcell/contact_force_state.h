// The run analysis's contact-force accumulator as plain arrays, exact (integers and the
// doubles as they were): a checkpoint stores it beside the snapshot, since no trajectory
// holds every step's contact forces, so that a resumed run's force distributions continue.
// core/analysis produces and restores it; core/io writes and reads it without knowing the
// analysis. One entry per strain chunk (analysis/strain_chunks.h), each holding the normal,
// tangential and rolling histograms (kinds 0, 1, 2) of its output steps.
// Chunk k, kind j: counts[(k * kKinds + j) * kBins + bin]; totals, records and
// zero_records[k * kKinds + j] (analysis::ForceHistogram's accessors).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shearcell {

struct ContactForceState {
  static constexpr std::size_t kKinds = 3;
  static constexpr std::size_t kBins = 100;  ///< analysis::ForceHistogram::kBins (checked there)
  std::int64_t items_per_chunk = 1;
  std::vector<double> strain_begin, strain_end;             ///< per chunk
  std::vector<std::int64_t> items;                          ///< output steps per chunk
  std::vector<std::int64_t> counts;                         ///< chunks x kKinds x kBins
  std::vector<std::int64_t> totals, records, zero_records;  ///< chunks x kKinds
  std::size_t chunk_count() const { return items.size(); }
  bool operator==(const ContactForceState&) const = default;
};

}  // namespace shearcell
