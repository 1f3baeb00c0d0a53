// One force pass over the listed pairs: normal, tangential and rolling forces, torques and
// the normal-force sums S_i of the rotation threshold. One templated loop, instantiated per
// combination of laws and per measurement mode, chosen once per stage (physics.md;
// architecture.md "Model only what a scene requires").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "cell_geometry.h"
#include "laws/law_set.h"
#include "neighbor_list.h"
#include "shearcell/disc_state.h"
#include "shearcell/run_diagnostics.h"
#include "shearcell/scene.h"
#include "shearcell/snapshot.h"
#include "worker_team.h"

namespace shearcell {

/// What a pass measures besides forces.
enum class PassMode {
  forces,  ///< forces only (most steps)
  virial,  ///< + the contact stress sum (barostat steps)
  /// + the contact stress sum's xy alone, in parts per block of first discs (the energy
  /// ledger of a Lees-Edwards shear, every step; `virial` and the kinetic stress in its
  /// place cost a tenth of a frictionless step)
  shear_virial,
  record,  ///< + the contacts, fabric, counts (output steps)
  probe,   ///< a record of the current state that writes nothing (outputs outside the schedule)
};

/// The two discs of one contact of a record (i < j in list order).
struct ContactEnds {
  std::int32_t i = 0, j = 0;
};

/// What one listed pair contributes in this pass.
struct PairOutcome {
  bool touching = false;
  double fx = 0, fy = 0;  ///< force on i (the opposite acts on j)
  double torque_i = 0, torque_j = 0;
  double f_n = 0, f_t = 0, tau_roll = 0;
  double dx = 0, dy = 0;  ///< r_i - r_j, image-corrected
  double nx = 0, ny = 0;
  double r_ij = 0;
  double overlap = 0;  ///< h
  /// h / R_ij, computed where it is read: most passes only compare it with the largest so
  /// far, after may_exceed, so most contacts need not pay the division.
  double overlap_ratio() const { return overlap / r_ij; }
  double dissipated = 0;  ///< energy the contact took out of the motion over dt
  bool sliding = false;
};

/// Sums over the contacts of one pass (all in the units of sum f d, not yet / V).
struct PassTally {
  double virial[2][2] = {{0, 0}, {0, 0}};  ///< sum f_alpha d_beta, f on i, d = r_i - r_j
                                           ///< (shear_virial: [0][1] only)
  double max_overlap_ratio = 0;            ///< max h / R_ij
  std::int32_t worst_i = -1, worst_j = -1;
  double dissipated = 0;  ///< energy the contacts took out of the motion in this step
  // record and probe only
  double fabric[2][2] = {{0, 0}, {0, 0}};  ///< sum n n over free-free contacts
  double overlap_sum = 0;                  ///< sum of h / R_ij over the contacts
  std::int64_t large_overlaps = 0;         ///< contacts with h / R_ij > large_overlap
  std::int64_t free_free = 0, free_wall = 0, sliding = 0;
  std::vector<ContactEnds> contacts;  ///< every contact (the rattler count needs no more)
  /// Set by the caller: fill `forces` too (frames that store contacts, observers of the
  /// shear's contact forces). A million discs' list is 40 MB; counting needs only the ends.
  bool list_forces = false;
  std::vector<ContactForce> forces;

  // scratch of the threaded pass, per thread
  struct Crossing {
    std::size_t k;  ///< the pair
    PairOutcome outcome;
  };
  struct alignas(64) Slice {  // a cache line of its own: no false sharing between threads
    /// The outcomes of the thread's pairs whose second disc a later thread owns, in list
    /// order (those that touch or end a spring: the others contribute nothing).
    std::vector<Crossing> crossing;
    std::vector<std::array<double, 4>> virial_parts;  ///< each first disc's, in list order
    std::size_t disc_begin = 0, disc_end = 0;         ///< the discs the thread owns
    std::size_t pair_begin = 0, pair_end = 0;         ///< the pairs whose first disc it owns
    double dissipated = 0, max_ratio = 0;
    std::int64_t worst = -1;  ///< pair of max_ratio
  };
  std::vector<Slice> slices;

  /// Zeroes every sum; the buffers keep their capacity.
  void clear() {
    PassTally fresh;
    fresh.list_forces = list_forces;
    fresh.contacts = std::move(contacts);
    fresh.contacts.clear();
    fresh.forces = std::move(forces);
    fresh.forces.clear();
    fresh.slices = std::move(slices);
    *this = std::move(fresh);
  }
};

/// team may be null (or of one thread): the serial pass. Either gives the same bits.
using ForcePassFn = void (*)(DiscState&, NeighborList&, const CellGeometry&, const LawParameters&,
                             double dt, PassTally&, WorkerTeam* team);

/// The instantiation for these laws and this mode (forces, virial, shear_virial or record).
ForcePassFn select_force_pass(const LawParameters& laws, PassMode mode);

/// A probe measures what a record pass would, from the same kernel and to the same bits,
/// and leaves the discs and springs as they were: the springs it advances stay local.
using ProbePassFn = void (*)(const DiscState&, const NeighborList&, const CellGeometry&,
                             const LawParameters&, double dt, PassTally&);
ProbePassFn select_probe_pass(const LawParameters& laws);

/// Energy stored in the contacts of the listed pairs: normal overlaps and springs.
double contact_elastic_energy(const DiscState& d, const NeighborList& list,
                              const CellGeometry& geom, const LawParameters& laws);

}  // namespace shearcell
