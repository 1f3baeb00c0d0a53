// One force pass over the listed pairs: normal, tangential and rolling forces, torques and
// the normal-force sums S_i of the rotation threshold. One templated loop, instantiated per
// combination of laws and per measurement mode, chosen once per stage (physics.md;
// architecture.md "Model only what a scene requires").
#pragma once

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
  record,  ///< + per-contact forces, fabric, counts (output steps)
};

/// Sums over the contacts of one pass (all in the units of sum f d, not yet / V).
struct PassTally {
  double virial[2][2] = {{0, 0}, {0, 0}};  ///< sum f_alpha d_beta, f on i, d = r_i - r_j
  double max_overlap_ratio = 0;            ///< max h / R_ij
  std::int32_t worst_i = -1, worst_j = -1;
  double dissipated = 0;  ///< energy the contacts took out of the motion in this step
  // record mode only
  double fabric[2][2] = {{0, 0}, {0, 0}};  ///< sum n n over free-free contacts
  double overlap_sum = 0;                  ///< sum of h / R_ij over the contacts
  std::int64_t large_overlaps = 0;         ///< contacts with h / R_ij > large_overlap
  std::int64_t free_free = 0, free_wall = 0, sliding = 0;
  std::vector<std::int32_t> contacts_of;  ///< contacts per disc
  std::vector<ContactForce> forces;

  // scratch of the threaded pass
  struct PairForces {
    bool touching;
    double fx, fy, torque_i, torque_j, f_n, dx, dy, nx, ny, r_ij, tau_roll;
  };
  std::vector<PairForces> pair_outcomes;
  std::vector<double> disc_virial;

  /// Zeroes every sum; the buffers keep their capacity.
  void clear() {
    PassTally fresh;
    fresh.contacts_of = std::move(contacts_of);
    fresh.forces = std::move(forces);
    fresh.forces.clear();
    fresh.pair_outcomes = std::move(pair_outcomes);
    fresh.disc_virial = std::move(disc_virial);
    *this = std::move(fresh);
  }
};

/// team may be null (or of one thread): the serial pass. Either gives the same bits.
using ForcePassFn = void (*)(DiscState&, NeighborList&, const CellGeometry&, const LawParameters&,
                             double dt, PassTally&, WorkerTeam* team);

/// The instantiation for these laws and this mode.
ForcePassFn select_force_pass(const LawParameters& laws, PassMode mode);

/// What a force pass overwrites: the discs' forces, torques and threshold sums, and the
/// list's springs. Kept aside before a pass and put back after it, they let a record pass
/// measure the current state and leave it to the bit as it was, holding only these arrays
/// twice rather than the whole world.
class PassWrites {
 public:
  void keep(const DiscState& d, const NeighborList& list);
  /// Swaps the kept arrays back in (what the pass wrote ends here, and goes with *this).
  void put_back(DiscState& d, NeighborList& list);

 private:
  std::vector<double> fx_, fy_, torque_, normal_sum_, normal_vector_x_, normal_vector_y_,
      rolling_torque_;
  PairSprings springs_;
};

/// Energy stored in the contacts of the listed pairs: normal overlaps and springs.
double contact_elastic_energy(const DiscState& d, const NeighborList& list,
                              const CellGeometry& geom, const LawParameters& laws);

}  // namespace shearcell
