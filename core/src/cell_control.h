// The cell's own motion (physics.md "Boundaries"): the compression at a fixed strain rate,
// the barostat M L'' = L (s - s_conf) - g L' on the periodic lengths, the Lees-Edwards
// offset, and the total stress they respond to.
#pragma once

#include <array>
#include <cstddef>

#include "shearcell/scene.h"
#include "world.h"

namespace shearcell {

/// Does a compress stage end on a pressure (not on a solid fraction)?
inline bool compresses_to_pressure(const Scene& scene, const Stage& st) {
  return !st.solid_fraction && !scene.boundary.solid_fraction;
}

class CellControl {
 public:
  explicit CellControl(const Scene& scene) : scene_(scene) {}

  void set_times(StepTimes times) { times_ = times; }
  /// Which periodic lengths the barostat drives in this stage (phase).
  void configure(bool barostat_x, bool barostat_y) {
    barostat_x_ = barostat_x;
    barostat_y_ = barostat_y;
  }
  bool barostat() const { return barostat_x_ || barostat_y_; }
  /// Whether a barostat holds the confining pressure in some stage: its first step reads
  /// the stress of the pass before it, whatever stage that pass was in.
  bool controls_pressure(const World& w) const { return confining() > 0 && !w.walls(); }

  /// Compress phase 0: shrinks the cell (or lowers the top wall) towards the stage's
  /// target at kCompressionRatePerContactTime, slowing down as the load builds up.
  void compress_at_rate(World& w, const Stage& st);
  /// x offset of the Lees-Edwards images advances by gamma_dot L_y dt.
  void advance_lees_edwards(World& w) const;
  /// The barostat's half kick of dL/dt.
  void barostat_kick(World& w, double half) const;
  /// The barostat's drift: the box and every disc scaled to the new lengths. `virial` is
  /// the contact sum of the last pass, for the work the scaling did.
  void barostat_drift(World& w, const double (&virial)[2][2]);
  /// Total stress xx, yy of the last pass (contacts + kinetic), for the barostat and the
  /// pressure criteria. `kinetic`: the sums of kinetic_stress_terms over the free discs.
  void update_stress(World& w, const double (&virial)[2][2],
                     const std::array<double, 2>& kinetic) const;
  /// Free disc i's kinetic stress terms, m u_x^2 and m u_y^2 (u about the streaming profile).
  static std::array<double, 2> kinetic_stress_terms(const World& w, std::size_t i) {
    const DiscState& d = w.d;
    const double ux = d.vx[i] - w.streaming_vx(d.y[i]);
    return {d.mass[i] * ux * ux, d.mass[i] * d.vy[i] * d.vy[i]};
  }
  /// Work the box scaling did on the grains since the last call.
  double take_box_work() {
    const double work = box_work_;
    box_work_ = 0;
    return work;
  }

  double confining() const { return scene_.boundary.confining_pressure.value_or(0.0); }

 private:
  double barostat_mass(const World& w) const;
  double barostat_damping(const World& w) const;

  const Scene& scene_;
  StepTimes times_;
  bool barostat_x_ = false, barostat_y_ = false;
  double box_work_ = 0;
};

}  // namespace shearcell
