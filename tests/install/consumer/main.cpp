// Two Hertz discs collide head on in a periodic box; the installed engine must conserve
// their momentum and print its version. Exit 0 on success.
#include <cmath>
#include <cstdio>

#include "shearcell/simulation.h"
#include "shearcell/version.h"

int main() {
  shearcell::Scene scene;
  scene.name = "consumer";
  scene.particles.discs = {{{4.0, 5.0}, 0.5, {0.25, 0.0}, 0.0},
                           {{6.0, 5.0}, 0.5, {-0.25, 0.0}, 0.0}};
  scene.boundary.type = shearcell::BoundaryType::periodic;
  scene.boundary.box = shearcell::Vec2{10.0, 10.0};
  scene.contact.normal = {shearcell::NormalModel::hertz, 1e4, 0.0};
  shearcell::Stage run;
  run.kind = shearcell::StageKind::run;
  run.steps = 40000;
  scene.protocol = {run};
  scene.integration.dt = 1e-4;
  shearcell::Simulation sim(scene);
  if (sim.setup_failure()) {
    std::fprintf(stderr, "setup failed: %s\n", sim.setup_failure()->message.c_str());
    return 1;
  }
  shearcell::RunObserver observer;
  shearcell::CancelToken cancel;
  const shearcell::RunResult result = sim.run(observer, cancel);
  if (result.status != shearcell::RunStatus::succeeded) {
    std::fprintf(stderr, "run %s: %s\n", shearcell::to_string(result.status),
                 result.failure ? result.failure->message.c_str() : "");
    return 1;
  }
  const auto& d = sim.discs();
  const double px = d.mass[0] * d.vx[0] + d.mass[1] * d.vx[1];
  std::printf("shearcell %s: momentum %.3g, v0 %.6f\n", shearcell::version_string(), px, d.vx[0]);
  // Elastic head-on collision of equal discs: they exchange velocities.
  return std::abs(px) < 1e-12 && std::abs(d.vx[0] + 0.25) < 1e-3 ? 0 : 1;
}
