// Scenes built in C++ for the engine's tests: small listed systems with known answers.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "shearcell/scene.h"
#include "shearcell/simulation.h"

namespace shearcell::testing {

inline ContactModel hertz(double k, double damping = 0) {
  ContactModel m;
  m.normal = {NormalModel::hertz, k, damping};
  return m;
}

inline SpringLaw spring(double k, double damping, double mu_s, double mu_d) {
  return SpringLaw{k, damping, mu_s, mu_d};
}

/// A listed scene in a periodic box that runs `steps` free steps with a frame every step.
inline Scene listed_scene(std::vector<ListedDisc> discs, Vec2 box, ContactModel contact, double dt,
                          std::int64_t steps, bool frames = true) {
  Scene s;
  s.name = "test";
  s.particles.density = 1.0;
  s.particles.discs = std::move(discs);
  s.boundary.type = BoundaryType::periodic;
  s.boundary.box = box;
  s.contact = contact;
  Stage run;
  run.kind = StageKind::run;
  run.steps = steps;
  s.protocol = {run};
  s.integration.dt = dt;
  s.integration.max_overlap = 0.5;
  if (frames) s.output.frames_every = Interval{IntervalUnit::steps, 1};
  s.output.observables_every = Interval{IntervalUnit::steps, 1e9};
  return s;
}

/// A small frictional packing (the paper's contact model at k_n = 1e4, mu_c = 0.2) under
/// sigma_conf = 1: a frictionless compression, then shear at I = 1e-2 to `strain`, with a
/// record every 0.01 of strain.
inline Scene small_sheared_packing(BoundaryType type, std::int64_t count, double strain,
                                   std::uint64_t seed) {
  Scene s;
  s.seed = seed;
  s.particles.count = count;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.boundary.type = type;
  s.boundary.confining_pressure = 1.0;
  s.contact = hertz(1e4, 50);
  s.contact.tangential = spring(8e3, 25, 0.4, 0.32);
  s.contact.rolling = spring(2e3, 10, 0.1, 0.08);
  s.contact.rotation_threshold = RotationThreshold{0.2};
  Stage compress;
  compress.kind = StageKind::compress;
  compress.until.kinetic_energy_per_disc = 1e-4;
  compress.max_steps = 200000;
  compress.contact = hertz(1e4, 50);
  Stage shear;
  shear.kind = StageKind::shear;
  shear.inertial_number = 1e-2;
  shear.strain = strain;
  s.protocol = {compress, shear};
  s.integration.dt_fraction = 0.02;
  s.output.observables_every = Interval{IntervalUnit::strain, 0.01};
  return s;
}

/// The same packing sheared at constant volume (Lees-Edwards, no barostat): the energy
/// ledger's boundary work comes from the contact virial's xy alone on most steps.
inline Scene constant_volume_shear(std::int64_t count, double strain, std::uint64_t seed) {
  Scene s = small_sheared_packing(BoundaryType::lees_edwards, count, strain, seed);
  s.boundary.confining_pressure.reset();
  s.boundary.solid_fraction = 0.84;
  s.protocol[1].inertial_number.reset();
  s.protocol[1].shear_rate = 0.05;
  s.integration.characteristic_overlap = 0.01;  // no pressure to take h* from
  return s;
}

inline double disc_mass(double r, double density = 1.0) {
  return density * std::numbers::pi * r * r;
}

/// Calls a function on every frame; keeps nothing else.
class FrameProbe : public RunObserver {
 public:
  explicit FrameProbe(std::function<void(const Frame&)> f) : f_(std::move(f)) {}
  void on_frame(const Frame& frame) override { f_(frame); }

 private:
  std::function<void(const Frame&)> f_;
};

/// Runs a scene to the end and returns the simulation (for its final state).
inline RunResult run_to_end(Simulation& sim, RunObserver& obs) {
  CancelToken cancel;
  return sim.run(obs, cancel);
}

}  // namespace shearcell::testing
