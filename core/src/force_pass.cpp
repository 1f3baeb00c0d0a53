// The force pass for the scene's table of normal laws (laws/normal_laws.h).
#include "force_pass.h"

#include "force_pass_loops.h"

namespace shearcell {

double contact_elastic_energy(const DiscState& d, const NeighborList& list,
                              const CellGeometry& geom, const LawParameters& laws) {
  return contact_elastic_energy_in<laws::NormalLaws>(d, list, geom, laws);
}

ForcePassFn select_force_pass(const LawParameters& laws, PassMode mode) {
  return select_force_pass_in<laws::NormalLaws>(laws, mode);
}

ProbePassFn select_probe_pass(const LawParameters& laws) {
  return select_probe_pass_in<laws::NormalLaws>(laws);
}

}  // namespace shearcell
