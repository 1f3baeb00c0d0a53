// What the run's diagnostics (run_diagnostics.h) are fed with: the energy the grains hold,
// the work the boundaries did on them in a step, and when a stage's balance begins.
// physics.md "Energy balance".
#pragma once

#include "force_pass.h"
#include "run_diagnostics.h"
#include "shearcell/simulation.h"
#include "world.h"

namespace shearcell {

class EnergyLedger {
 public:
  DiagnosticsTracker tracker;

  /// Kinetic energy (about the streaming profile for Lees-Edwards, whose wrap changes the
  /// lab-frame velocity) and the energy stored in the contacts.
  static HeldEnergy held(const World& w, const LawParameters& laws);

  /// Starts the tracker: the periods the time step is judged against and an energy too
  /// small to judge (every disc moving by 1e-6 of its radius per period).
  void start(const World& w, const RunInfo& info, StepTimes times, bool hertz,
             double characteristic_overlap_ratio, std::int64_t step);

  /// A stage the balance covers begins: every stage but compress (drag and affine moves
  /// are preparation).
  void begin_stage(const Stage* st, const World& w, const LawParameters& laws);

  /// Work the boundaries did on the grains in the step just taken (trapezoidal in the load):
  /// the top wall through its contacts; the Lees-Edwards images through the shear stress,
  /// -gamma_dot (sum f_x d_y + sum m u_x u_y) dt; the barostat through the box scaling.
  /// `kinetic_xy`: the sum of kinetic_shear_term over the free discs (Lees-Edwards only).
  double boundary_work_of_step(const World& w, const double (&virial)[2][2], double kinetic_xy,
                               double box_work, double dt);
  /// Free disc i's m u_x u_y (u about the streaming profile).
  static double kinetic_shear_term(const World& w, std::size_t i) {
    const DiscState& d = w.d;
    return d.mass[i] * (d.vx[i] - w.streaming_vx(d.y[i])) * d.vy[i];
  }

 private:
  double previous_load_[2] = {0, 0};  ///< wall force or LE shear stress sum
  bool have_load_ = false;
};

/// Lees-Edwards with the images moving: the shear stress does work.
inline bool lees_edwards_shear(const World& w) {
  return w.lees_edwards() && w.cell.shear_rate != 0;
}

}  // namespace shearcell
