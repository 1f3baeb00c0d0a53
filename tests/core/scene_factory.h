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
