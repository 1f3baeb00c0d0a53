// Verlet list of candidate pairs, built from a cell list and kept while no pair can have
// closed its skin. Pairs are stored in canonical order (i < j, i then j ascending), so the
// force sums, and therefore the run, do not depend on when the list was rebuilt: a resumed
// run is bit-identical to an uninterrupted one. The contact springs live beside the pairs
// and are carried over to the new list on every rebuild.
#pragma once

#include <cstdint>
#include <vector>

#include "cell_geometry.h"
#include "shearcell/disc_state.h"
#include "shearcell/snapshot.h"

namespace shearcell {

class WorkerTeam;

/// Spring history, one entry per listed pair (only touching pairs hold non-zero values).
struct PairSprings {
  std::vector<double> xi_t, xi_r;
  std::vector<std::uint8_t> sliding, rolling_sliding;
  void resize(std::size_t n);
};

class NeighborList {
 public:
  /// `skin`: extra distance beyond touching. `keep_springs`: carry springs of pairs that
  /// stay listed. Wall-wall pairs are never listed.
  /// A team (optional) lists the pairs of a slice of the first discs per thread; the list
  /// is the same.
  void build(const DiscState& discs, const CellGeometry& geom, double skin, bool keep_springs,
             WorkerTeam* team = nullptr);

  /// Accumulates the motion since the last build; true when the list may be stale.
  /// `box_motion` bounds how far images moved (offset and box length changes).
  bool stale(double max_displacement, double box_motion) const;
  double skin() const { return skin_; }
  std::int64_t builds() const { return builds_; }

  std::size_t size() const { return first_.size(); }
  /// The share of the listed pairs whose discs fall in different ones of `parts` equal
  /// slices of the discs: about what a team of `parts` threads hands over between them.
  /// Small when the discs are numbered along a space-filling curve (a slice is a compact
  /// region), 1 - 1/parts when they are numbered at random.
  double crossing_share(std::size_t discs, int parts) const;
  std::vector<std::int32_t> first_, second_;  ///< pair k = (first_[k], second_[k])
  PairSprings springs;
  /// Active springs as a list (for checkpoints) and back.
  std::vector<ContactSpring> export_springs() const;
  void import_springs(const std::vector<ContactSpring>& springs);

 private:
  double skin_ = 0;
  std::int64_t builds_ = 0;
  // scratch kept between builds to avoid reallocations
  std::vector<std::int32_t> cell_start_, cell_items_, candidates_;
  struct Part {  // a thread's pairs while a team builds the list (freed after each build)
    std::vector<std::int32_t> first, second, candidates;
  };
  std::vector<Part> parts_;
};

}  // namespace shearcell
