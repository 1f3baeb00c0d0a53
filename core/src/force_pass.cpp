// The force pass for the scene's table of normal laws (laws/normal_laws.h).
#include "force_pass.h"

#include "force_pass_loops.h"

namespace shearcell {

double contact_elastic_energy(const DiscState& d, const NeighborList& list,
                              const CellGeometry& geom, const LawParameters& laws) {
  return contact_elastic_energy_in<laws::NormalLaws>(d, list, geom, laws);
}

void PassWrites::keep(const DiscState& d, const NeighborList& list) {
  fx_ = d.fx;
  fy_ = d.fy;
  torque_ = d.torque;
  normal_sum_ = d.normal_sum;
  normal_vector_x_ = d.normal_vector_x;
  normal_vector_y_ = d.normal_vector_y;
  rolling_torque_ = d.rolling_torque;
  springs_ = list.springs;
}

void PassWrites::put_back(DiscState& d, NeighborList& list) {
  d.fx.swap(fx_);
  d.fy.swap(fy_);
  d.torque.swap(torque_);
  d.normal_sum.swap(normal_sum_);
  d.normal_vector_x.swap(normal_vector_x_);
  d.normal_vector_y.swap(normal_vector_y_);
  d.rolling_torque.swap(rolling_torque_);
  std::swap(list.springs, springs_);
}

ForcePassFn select_force_pass(const LawParameters& laws, PassMode mode) {
  return select_force_pass_in<laws::NormalLaws>(laws, mode);
}

}  // namespace shearcell
