// The loops of the force pass, as templates over the laws (see force_pass.h). Only
// force_pass.cpp instantiates them for the scene's table (laws::NormalLaws); a test may
// instantiate them for a table of its own (tests/core/law_registry_test.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "disc_block_sums.h"
#include "force_pass.h"

namespace shearcell {

namespace force_pass_detail {

/// The arrays a pass reads, as raw pointers held by value: through the vectors of
/// DiscState, every store to a force would make the compiler reload every array's address.
struct DiscInputs {
  const double *x, *y, *vx, *vy, *omega, *radius, *inv_mass;
  explicit DiscInputs(const DiscState& d)
      : x(d.x.data()),
        y(d.y.data()),
        vx(d.vx.data()),
        vy(d.vy.data()),
        omega(d.omega.data()),
        radius(d.radius.data()),
        inv_mass(d.inv_mass.data()) {}
};

/// The pair list and its springs, as raw pointers (see DiscInputs); read-only for a pass
/// that writes nothing (a probe).
template <bool Writes>
struct PairArrays {
  template <class T>
  using Ptr = std::conditional_t<Writes, T*, const T*>;
  const std::int32_t *first, *second;
  Ptr<double> xi_t, xi_r;
  Ptr<std::uint8_t> sliding, rolling_sliding;
  explicit PairArrays(std::conditional_t<Writes, NeighborList&, const NeighborList&> list)
      : first(list.first_.data()),
        second(list.second_.data()),
        xi_t(list.springs.xi_t.data()),
        xi_r(list.springs.xi_r.data()),
        sliding(list.springs.sliding.data()),
        rolling_sliding(list.springs.rolling_sliding.data()) {}
};

/// The law of a template slot from the stage's parameters: the slot's own type, or the
/// empty "No..." law when the slot is off.
template <class Law, class Block>
Law law_of_slot(const Block& block) {
  if constexpr (Law::enabled)
    return Law(block);
  else
    return Law{};
}

/// Writes: the springs advanced by a pass are stored (false: a probe, they stay local).
template <class Normal, class Tangential, class Rolling, bool Writes = true>
struct PairKernel {
  const Normal normal;
  const Tangential tangential;  // copies: a law behind a reference is reloaded per pair
  const Rolling rolling;
  const DiscInputs d;
  const PairArrays<Writes> pairs;
  const CellGeometry geom;
  const double dt;

  PairKernel(const LawParameters& params, const DiscState& discs,
             std::conditional_t<Writes, NeighborList&, const NeighborList&> list,
             const CellGeometry& g, double step)
      : normal(Normal::from(params.normal)),
        tangential(law_of_slot<Tangential>(params.tangential)),
        rolling(law_of_slot<Rolling>(params.rolling)),
        d(discs),
        pairs(list),
        geom(g),
        dt(step) {}

  /// True when pair k's springs hold exactly +0 and no slip: ending them would add +0 to
  /// the dissipation and write what is there, so the pass may skip it (same bits).
  bool springs_at_rest(std::size_t k) const {
    bool rest = true;
    if constexpr (Tangential::enabled)
      rest = std::bit_cast<std::uint64_t>(pairs.xi_t[k]) == 0 && !pairs.sliding[k];
    if constexpr (Rolling::enabled)
      rest = rest && std::bit_cast<std::uint64_t>(pairs.xi_r[k]) == 0 && !pairs.rolling_sliding[k];
    return rest;
  }

  /// Whether pair k's discs touch: operator()'s contact test alone. Kept apart on purpose:
  /// the kernel sharing it through a returned struct was slower in 6 of 6 interleaved
  /// runs (1.4e7 against 2.2e7 particle-steps per CPU s, full model, 1024 discs,
  /// 2026-12-21, on a machine that also gives 1.4e7 to unchanged code now and then).
  bool touching(std::size_t k) const {
    const auto i = static_cast<std::size_t>(pairs.first[k]);
    const auto j = static_cast<std::size_t>(pairs.second[k]);
    double dx = d.x[i] - d.x[j], dy = d.y[i] - d.y[j], dvx = 0;
    geom.nearest_image(dx, dy, dvx);
    const double r_sum = d.radius[i] + d.radius[j];
    return dx * dx + dy * dy < r_sum * r_sum;
  }

  /// Evaluates pair k and advances its springs (ends them when the discs separate).
  /// Forced inline: called out of line, the outcome goes through memory for every pair
  /// (half of a full-model step was the call).
  [[gnu::always_inline]] PairOutcome operator()(std::size_t k) const {
    PairOutcome out;
    const auto i = static_cast<std::size_t>(pairs.first[k]);
    const auto j = static_cast<std::size_t>(pairs.second[k]);
    double dx = d.x[i] - d.x[j], dy = d.y[i] - d.y[j], dvx = d.vx[i] - d.vx[j];
    geom.nearest_image(dx, dy, dvx);
    const double r_sum = d.radius[i] + d.radius[j];
    const double dist2 = dx * dx + dy * dy;
    if (dist2 >= r_sum * r_sum) {
      if (springs_at_rest(k)) return out;  // nothing to end (most listed pairs)
      // A spring that ends with the contact takes its energy with it.
      const double r_ij = d.radius[i] * d.radius[j] / r_sum;
      if constexpr (Tangential::enabled) {
        out.dissipated += tangential.energy(pairs.xi_t[k], r_ij);
        if constexpr (Writes) {
          pairs.xi_t[k] = 0;
          pairs.sliding[k] = 0;
        }
      }
      if constexpr (Rolling::enabled) {
        out.dissipated += rolling.energy(pairs.xi_r[k], r_ij);
        if constexpr (Writes) {
          pairs.xi_r[k] = 0;
          pairs.rolling_sliding[k] = 0;
        }
      }
      return out;
    }
    const double dist = std::sqrt(dist2);
    const double nx = dx / dist, ny = dy / dist;
    const double tx = -ny, ty = nx;
    const double h = r_sum - dist;
    const double r_ij = d.radius[i] * d.radius[j] / r_sum;
    const double m_ij = 1.0 / (d.inv_mass[i] + d.inv_mass[j]);  // wall discs: m_ij = m_free
    const double a_i = d.radius[i] - 0.5 * h, a_j = d.radius[j] - 0.5 * h;
    const double dvy = d.vy[i] - d.vy[j];
    const double v_n = dvx * nx + dvy * ny;
    const double v_t = dvx * tx + dvy * ty - (a_i * d.omega[i] + a_j * d.omega[j]);
    out.touching = true;
    out.overlap = h;
    out.f_n = laws::normal_force(normal, h, r_ij, m_ij, v_n);
    out.dissipated = laws::normal_dissipation(normal, out.f_n, h, r_ij, m_ij, v_n, dt);
    if constexpr (Tangential::enabled) {
      bool slid = false;
      double lost = 0, xi = pairs.xi_t[k];
      out.f_t = tangential.force(xi, v_t, r_ij, m_ij, out.f_n, dt, slid, lost);
      if constexpr (Writes) {
        pairs.xi_t[k] = xi;
        pairs.sliding[k] = slid;
      }
      out.sliding = slid;
      out.dissipated += lost;
    }
    if constexpr (Rolling::enabled) {
      bool rolled = false;
      double lost = 0, xi = pairs.xi_r[k];
      const double v_r = r_ij * (d.omega[i] - d.omega[j]);
      const double f_r = rolling.force(xi, v_r, r_ij, m_ij, out.f_n, dt, rolled, lost);
      if constexpr (Writes) {
        pairs.xi_r[k] = xi;
        pairs.rolling_sliding[k] = rolled;
      }
      out.dissipated += lost;
      out.tau_roll = r_ij * f_r;  // tau_i = R_ij (n x f_r)_z, tau_j = -tau_i
    }
    out.fx = out.f_n * nx + out.f_t * tx;
    out.fy = out.f_n * ny + out.f_t * ty;
    // (l_i x f_t)_z = -a_i f_t and (l_j x -f_t)_z = -a_j f_t: the same contact point, so
    // the pair's angular momentum is conserved.
    out.torque_i = -a_i * out.f_t + out.tau_roll;
    out.torque_j = -a_j * out.f_t - out.tau_roll;
    out.dx = dx;
    out.dy = dy;
    out.nx = nx;
    out.ny = ny;
    out.r_ij = r_ij;
    return out;
  }
};

/// False only when h / R_ij cannot exceed `ratio`: a test without the division, with a
/// margin far above its rounding, so the exact comparison after it sees every candidate.
inline bool may_exceed(const PairOutcome& o, double ratio) {
  return o.overlap > ratio * o.r_ij * (1 - 1e-9);
}

/// The virial is summed in parts, one per first disc of the pairs (shear_virial: per block
/// of first discs), then over the parts in order: the serial and the threaded pass use this
/// one order (a thread's share holds whole blocks), so they agree to the bit.
template <PassMode Mode>
struct VirialSum {
  double total[2][2] = {{0, 0}, {0, 0}};
  double part[2][2] = {{0, 0}, {0, 0}};
  /// The part pair k's terms go to, from its first disc. A part per disc keeps the bits
  /// the records and the barostat had before the blocks. A part per block closes 16 times
  /// less often: a step ran 3-6% faster so at 16384 discs, and the full model 2% slower at
  /// 1024 (2026-12-24, against parts per disc).
  static std::int32_t part_of(std::int32_t first) {
    if constexpr (Mode == PassMode::shear_virial)
      return first / static_cast<std::int32_t>(kSumBlock);
    else
      return first;
  }
  void add(const PairOutcome& o) {
    part[0][1] += o.fx * o.dy;
    if constexpr (Mode != PassMode::shear_virial) {
      part[0][0] += o.fx * o.dx;
      part[1][0] += o.fy * o.dx;
      part[1][1] += o.fy * o.dy;
    }
  }
  void close_part() { add_part(take_part()); }
  /// The part summed so far, and a fresh one (a thread's parts, added later in order).
  std::array<double, 4> take_part() {
    const std::array<double, 4> out = {part[0][0], part[0][1], part[1][0], part[1][1]};
    part[0][0] = part[0][1] = part[1][0] = part[1][1] = 0;
    return out;
  }
  void add_part(const std::array<double, 4>& p) {
    total[0][0] += p[0];
    total[0][1] += p[1];
    total[1][0] += p[2];
    total[1][1] += p[3];
  }
};

/// Sizes the threshold sums its reading needs (magnitude_of_sum, sliding_only): a pass zeroes
/// them with DiscSums::reset before it adds.
inline void size_threshold_sums(DiscState& d, const LawParameters& params) {
  if (params.threshold.normal_vector) {
    d.normal_vector_x.resize(d.size());
    d.normal_vector_y.resize(d.size());
  }
  if (params.threshold.rolling_apart) d.rolling_torque.resize(d.size());
}

/// Where a pass adds its contacts: the forces, the torques and the threshold's sums, as raw
/// pointers held by value (see DiscInputs). The serial and the threaded pass add through
/// it, so that every disc gets the same additions in the same form.
template <class Tangential, class Rolling>
struct DiscSums {
  double *fx, *fy, *torque;
  laws::ThresholdSums sums;
  DiscSums(DiscState& d, const LawParameters& params)
      : fx(d.fx.data()), fy(d.fy.data()), torque(d.torque.data()), sums(params.threshold.sums(d)) {}

  void add_on_i(std::size_t i, const PairOutcome& o) const {
    fx[i] += o.fx;
    fy[i] += o.fy;
    sums.add(i, +1, o.f_n, o.nx, o.ny, o.r_ij, o.tau_roll);
    if constexpr (Tangential::enabled || Rolling::enabled) torque[i] += o.torque_i;
  }
  void add_on_j(std::size_t j, const PairOutcome& o) const {
    fx[j] -= o.fx;
    fy[j] -= o.fy;
    sums.add(j, -1, o.f_n, o.nx, o.ny, o.r_ij, o.tau_roll);
    if constexpr (Tangential::enabled || Rolling::enabled) torque[j] += o.torque_j;
  }
  /// Zeroes the discs [begin, end) before anything is added to them: all of them (the
  /// serial pass), or a thread's own.
  void reset(std::size_t begin, std::size_t end) const {
    std::fill(fx + begin, fx + end, 0.0);
    std::fill(fy + begin, fy + end, 0.0);
    std::fill(torque + begin, torque + end, 0.0);
    if (sums.normal_sum) std::fill(sums.normal_sum + begin, sums.normal_sum + end, 0.0);
    if (sums.normal_vector_x) {
      std::fill(sums.normal_vector_x + begin, sums.normal_vector_x + end, 0.0);
      std::fill(sums.normal_vector_y + begin, sums.normal_vector_y + end, 0.0);
    }
    if (sums.rolling_torque) std::fill(sums.rolling_torque + begin, sums.rolling_torque + end, 0.0);
  }
};

/// What a pass of this mode may write: a probe reads the discs and the list only.
template <PassMode Mode>
struct PassTarget {
  using Discs = DiscState;
  using List = NeighborList;
};
template <>
struct PassTarget<PassMode::probe> {
  using Discs = const DiscState;
  using List = const NeighborList;
};

template <class Normal, class Tangential, class Rolling, PassMode Mode>
void serial_pass(typename PassTarget<Mode>::Discs& d, typename PassTarget<Mode>::List& list,
                 const CellGeometry& geom, const LawParameters& params, double dt,
                 PassTally& tally) {
  constexpr bool writes = Mode != PassMode::probe;
  constexpr bool records = Mode == PassMode::record || Mode == PassMode::probe;
  const PairKernel<Normal, Tangential, Rolling, writes> kernel(params, d, list, geom, dt);
  if constexpr (writes) size_threshold_sums(d, params);
  tally.clear();  // every sum starts afresh; the per-contact buffers keep their capacity
  if constexpr (records) {
    // The contact lists sized from a count first (output steps only): grown by doubling, a
    // million discs' list held up to twice its size, and 1.5 times while it grew.
    std::size_t contacts = 0;
    for (std::size_t k = 0; k < list.size(); ++k) contacts += kernel.touching(k);
    const std::size_t room = contacts + contacts / 32;
    if (tally.contacts.capacity() < contacts) tally.contacts.reserve(room);
    if (tally.list_forces && tally.forces.capacity() < contacts) tally.forces.reserve(room);
  }
  // Sums in locals and raw pointers, written back once: the same additions in the same
  // order as into the tally and the vectors, without a reload per pair.
  [[maybe_unused]] const auto out = [&] {
    if constexpr (writes)
      return DiscSums<Tangential, Rolling>(d, params);
    else
      return 0;  // a probe adds nothing
  }();
  if constexpr (writes) out.reset(0, d.size());
  const std::int32_t* const first = list.first_.data();
  const std::int32_t* const second = list.second_.data();
  const std::size_t pairs = list.size();
  double dissipated = 0, max_ratio = 0;
  std::int32_t worst_i = -1, worst_j = -1;
  VirialSum<Mode> virial;
  std::int32_t current_part = pairs ? virial.part_of(first[0]) : 0;
  for (std::size_t k = 0; k < pairs; ++k) {
    const PairOutcome o = kernel(k);
    dissipated += o.dissipated;
    if (!o.touching) continue;
    const auto i = static_cast<std::size_t>(first[k]);
    const auto j = static_cast<std::size_t>(second[k]);
    if constexpr (writes) {
      out.add_on_i(i, o);
      out.add_on_j(j, o);
    }
    if (may_exceed(o, max_ratio) && o.overlap_ratio() > max_ratio) {
      max_ratio = o.overlap_ratio();
      worst_i = static_cast<std::int32_t>(i);
      worst_j = static_cast<std::int32_t>(j);
    }
    if constexpr (Mode != PassMode::forces) {
      if (virial.part_of(first[k]) != current_part) {
        virial.close_part();
        current_part = virial.part_of(first[k]);
      }
      virial.add(o);
    }
    if constexpr (records) {
      const double ratio = o.overlap_ratio();
      tally.overlap_sum += ratio;
      tally.large_overlaps += ratio > diagnostic_limits::large_overlap;
      if (d.kind[i] == DiscKind::free && d.kind[j] == DiscKind::free) {
        ++tally.free_free;
        tally.fabric[0][0] += o.nx * o.nx;
        tally.fabric[0][1] += o.nx * o.ny;
        tally.fabric[1][0] += o.ny * o.nx;
        tally.fabric[1][1] += o.ny * o.ny;
      } else {
        ++tally.free_wall;
      }
      tally.sliding += o.sliding;
      tally.contacts.push_back({first[k], second[k]});
      if (tally.list_forces)
        tally.forces.push_back(
            {first[k], second[k], o.f_n, o.f_t, o.tau_roll, static_cast<std::uint8_t>(o.sliding)});
    }
  }
  virial.close_part();
  std::copy(&virial.total[0][0], &virial.total[0][0] + 4, &tally.virial[0][0]);
  tally.dissipated = dissipated;
  tally.max_overlap_ratio = max_ratio;
  tally.worst_i = worst_i;
  tally.worst_j = worst_j;
}

/// Splits the discs and the pairs between the `parts` threads of a team: thread t owns the
/// discs [disc_begin, disc_end) and the pairs whose first disc it owns (the list is sorted
/// by first disc), about an equal share of the pairs each, cut on the block boundaries of
/// the per-disc sums (disc_block_sums.h). A low index owns more pairs
/// (its partners come after it), so equal shares of the discs would give the first thread
/// three quarters of the pairs of a packing in random order.
inline void share_out(const NeighborList& list, std::size_t discs,
                      std::vector<PassTally::Slice>& slices) {
  const int parts = static_cast<int>(slices.size());
  std::size_t disc = 0;
  for (int t = 0; t < parts; ++t) {
    PassTally::Slice& s = slices[static_cast<std::size_t>(t)];
    s.disc_begin = disc;
    if (t + 1 == parts) {
      disc = discs;
    } else {
      const std::size_t k = slice(list.size(), t + 1, parts).first;  // the share's end
      disc = k < list.size() ? std::max(disc, nearest_block_boundary(
                                                  static_cast<std::size_t>(list.first_[k]), discs))
                             : discs;
    }
    s.disc_end = disc;
    auto first_pair_of = [&](std::size_t d) {
      return static_cast<std::size_t>(
          std::lower_bound(list.first_.begin(), list.first_.end(), static_cast<std::int32_t>(d)) -
          list.first_.begin());
    };
    s.pair_begin = first_pair_of(s.disc_begin);
    s.pair_end = t + 1 == parts ? list.size() : first_pair_of(s.disc_end);
  }
}

/// The same pass on a team, to the bit. Each thread owns the discs and pairs of its share
/// (share_out). First each evaluates the pairs of its share whose second disc a later thread
/// owns (`crossing`) and zeroes its discs. Then each adds to its discs the earlier threads'
/// crossing contacts, and walks its own pairs in list order, evaluating the others and
/// adding both ends at once: for each disc, the serial pass's additions in the serial
/// pass's order (a pair's second disc comes after its first, so an owned disc's pairs in
/// earlier shares precede those in its own). The virial's parts are summed in the serial
/// order at the end.
template <class Normal, class Tangential, class Rolling, PassMode Mode>
void threaded_pass(DiscState& d, NeighborList& list, const CellGeometry& geom,
                   const LawParameters& params, double dt, PassTally& tally, WorkerTeam& team) {
  const std::size_t n = d.size();
  const int parts = team.size();
  tally.clear();
  auto& slices = tally.slices;
  slices.resize(static_cast<std::size_t>(parts));
  share_out(list, n, slices);
  size_threshold_sums(d, params);  // every entry is zeroed below, by its owner
  const PairKernel<Normal, Tangential, Rolling> shared_kernel(params, d, list, geom, dt);
  const DiscSums<Tangential, Rolling> shared_out(d, params);
  const std::int32_t* const second = list.second_.data();
  team.run([&](int t) {
    // Copies of its own, so that the laws and the arrays are the loop's locals, as in the
    // serial pass, and not read through the captured reference after every store.
    const auto kernel = shared_kernel;
    PassTally::Slice& mine = slices[static_cast<std::size_t>(t)];
    mine.crossing.clear();
    const auto owned_end = static_cast<std::int32_t>(mine.disc_end);
    for (std::size_t k = mine.pair_begin; k < mine.pair_end; ++k) {
      if (second[k] < owned_end) continue;
      const PairOutcome o = kernel(k);
      if (o.touching || o.dissipated != 0) mine.crossing.push_back({k, o});
    }
    shared_out.reset(mine.disc_begin, mine.disc_end);
  });
  team.run([&](int t) {
    const auto kernel = shared_kernel;
    const auto out = shared_out;
    PassTally::Slice& mine = slices[static_cast<std::size_t>(t)];
    const std::size_t begin = mine.disc_begin, end = mine.disc_end;
    for (int earlier = 0; earlier < t; ++earlier)
      for (const PassTally::Crossing& c : slices[static_cast<std::size_t>(earlier)].crossing) {
        const auto j = static_cast<std::size_t>(second[c.k]);
        if (c.outcome.touching && j - begin < end - begin) out.add_on_j(j, c.outcome);
      }
    mine.virial_parts.clear();
    const auto owned_end = static_cast<std::int32_t>(end);
    double dissipated = 0, max_ratio = 0;  // in locals: the tally is written once
    std::int64_t worst = -1;
    VirialSum<Mode> virial;
    std::int32_t current_part =
        mine.pair_begin < mine.pair_end ? virial.part_of(list.first_[mine.pair_begin]) : 0;
    std::size_t next_crossing = 0;
    const PairOutcome apart;  // a crossing pair at rest that stays apart: nothing to add
    for (std::size_t k = mine.pair_begin; k < mine.pair_end; ++k) {
      const bool crosses = second[k] >= owned_end;
      const PairOutcome o =
          !crosses ? kernel(k)
          : next_crossing < mine.crossing.size() && mine.crossing[next_crossing].k == k
              ? mine.crossing[next_crossing++].outcome
              : apart;
      dissipated += o.dissipated;
      if (!o.touching) continue;
      const std::int32_t i = list.first_[k];
      out.add_on_i(static_cast<std::size_t>(i), o);
      if (!crosses) out.add_on_j(static_cast<std::size_t>(second[k]), o);
      if (may_exceed(o, max_ratio) && o.overlap_ratio() > max_ratio) {
        max_ratio = o.overlap_ratio();
        worst = static_cast<std::int64_t>(k);
      }
      if constexpr (Mode != PassMode::forces) {
        if (virial.part_of(i) != current_part) {
          mine.virial_parts.push_back(virial.take_part());
          current_part = virial.part_of(i);
        }
        virial.add(o);
      }
    }
    if constexpr (Mode != PassMode::forces) mine.virial_parts.push_back(virial.take_part());
    mine.dissipated = dissipated;
    mine.max_ratio = max_ratio;
    mine.worst = worst;
  });
  if constexpr (Mode != PassMode::forces) {
    VirialSum<Mode> virial;  // the serial pass's order: part after part, in list order
    for (const PassTally::Slice& slice_of_pairs : slices)
      for (const auto& part : slice_of_pairs.virial_parts) virial.add_part(part);
    std::copy(&virial.total[0][0], &virial.total[0][0] + 4, &tally.virial[0][0]);
  }
  for (const PassTally::Slice& slice_of_pairs : slices) {
    tally.dissipated += slice_of_pairs.dissipated;
    if (slice_of_pairs.max_ratio > tally.max_overlap_ratio) {
      tally.max_overlap_ratio = slice_of_pairs.max_ratio;
      const auto k = static_cast<std::size_t>(slice_of_pairs.worst);
      tally.worst_i = list.first_[k];
      tally.worst_j = list.second_[k];
    }
  }
}

template <class Normal, class Tangential, class Rolling, PassMode Mode>
void force_pass(DiscState& d, NeighborList& list, const CellGeometry& geom,
                const LawParameters& params, double dt, PassTally& tally, WorkerTeam* team) {
  // Output steps are rare: they keep the serial pass, which also lists the contacts.
  static_assert(Mode != PassMode::probe, "a probe has its own signature: probe_pass");
  if constexpr (Mode != PassMode::record) {
    if (team && team->size() > 1) {
      threaded_pass<Normal, Tangential, Rolling, Mode>(d, list, geom, params, dt, tally, *team);
      return;
    }
  }
  serial_pass<Normal, Tangential, Rolling, Mode>(d, list, geom, params, dt, tally);
}

/// pick.template operator()<Normal, Tangential, Rolling>() for the stage's laws.
template <class Normal, class Pick>
auto pick_laws(const LawParameters& p, Pick&& pick) {
  auto with_tangential = [&]<class Tangential>() {
    return p.has_rolling ? pick.template operator()<Normal, Tangential, laws::Rolling>()
                         : pick.template operator()<Normal, Tangential, laws::NoRolling>();
  };
  return p.has_tangential ? with_tangential.template operator()<laws::Tangential>()
                          : with_tangential.template operator()<laws::NoTangential>();
}

template <class Normal, class Tangential, class Rolling>
ForcePassFn pick_mode(PassMode mode) {
  switch (mode) {
    case PassMode::forces:
      return &force_pass<Normal, Tangential, Rolling, PassMode::forces>;
    case PassMode::virial:
      return &force_pass<Normal, Tangential, Rolling, PassMode::virial>;
    case PassMode::shear_virial:
      return &force_pass<Normal, Tangential, Rolling, PassMode::shear_virial>;
    case PassMode::record:
      return &force_pass<Normal, Tangential, Rolling, PassMode::record>;
    case PassMode::probe:
      return nullptr;  // select_probe_pass_in
  }
  return nullptr;
}

template <class Normal>
double elastic_energy(const Normal& normal, const DiscState& d, const NeighborList& list,
                      const CellGeometry& geom, const LawParameters& laws) {
  double energy = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto i = static_cast<std::size_t>(list.first_[k]);
    const auto j = static_cast<std::size_t>(list.second_[k]);
    double dx = d.x[i] - d.x[j], dy = d.y[i] - d.y[j], dvx = 0;
    geom.nearest_image(dx, dy, dvx);
    const double r_sum = d.radius[i] + d.radius[j];
    const double dist2 = dx * dx + dy * dy;
    if (dist2 >= r_sum * r_sum) continue;
    const double h = r_sum - std::sqrt(dist2);
    const double r_ij = d.radius[i] * d.radius[j] / r_sum;
    energy += normal.energy(h, r_ij);
    if (laws.has_tangential) energy += laws.tangential.energy(list.springs.xi_t[k], r_ij);
    if (laws.has_rolling) energy += laws.rolling.energy(list.springs.xi_r[k], r_ij);
  }
  return energy;
}

}  // namespace force_pass_detail

/// The pass for these laws and this mode, the normal law looked up in the table List.
template <class List>
ForcePassFn select_force_pass_in(const LawParameters& laws, PassMode mode) {
  return List::visit(laws.normal.model, [&](auto law) {
    return force_pass_detail::pick_laws<decltype(law)>(laws, [&]<class N, class T, class R>() {
      return force_pass_detail::pick_mode<N, T, R>(mode);
    });
  });
}

/// The probe for these laws, the normal law looked up in the table List.
template <class List>
ProbePassFn select_probe_pass_in(const LawParameters& laws) {
  return List::visit(laws.normal.model, [&](auto law) {
    return force_pass_detail::pick_laws<decltype(law)>(laws, []<class N, class T, class R>() {
      return static_cast<ProbePassFn>(&force_pass_detail::serial_pass<N, T, R, PassMode::probe>);
    });
  });
}

/// contact_elastic_energy with the normal law looked up in the table List.
template <class List>
double contact_elastic_energy_in(const DiscState& d, const NeighborList& list,
                                 const CellGeometry& geom, const LawParameters& laws) {
  return List::visit(laws.normal.model, [&](auto law) {
    return force_pass_detail::elastic_energy(decltype(law)::from(laws.normal), d, list, geom, laws);
  });
}

}  // namespace shearcell
