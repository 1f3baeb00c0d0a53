// shearcell validate SCENE.json: every problem with its JSON Pointer, or what the engine
// would use (contact time, time step, laws).
#include <cstdio>

#include "command_line.h"
#include "commands.h"
#include "exit_code.h"
#include "scene_file.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/run/simulation_factory.h"

namespace shearcell::cli {

const char* const validate_usage =
    "usage: shearcell validate SCENE.json\n"
    "\n"
    "Checks a scene. Every problem is printed on stderr as 'SCENE: /json/pointer: what is\n"
    "wrong' and the exit code is 2. A valid scene is set up (packing generated or read) and\n"
    "the contact time t_c, the time step dt and the contact laws are printed.\n";

int validate_command(const std::vector<std::string>& args) {
  const CommandLine cl(args, {}, {"--help"});
  if (cl.flag("--help")) {
    std::fputs(validate_usage, stdout);
    return exit_ok;
  }
  if (cl.positionals().size() != 1) throw UsageError("validate takes exactly one SCENE.json");
  const SceneFile file(cl.positionals()[0]);
  if (file.report_if_unusable()) return exit_usage;
  try {
    const auto sim =
        run::make_simulation(file.scene(), run::PackingSource::of(file.scene()), EngineOptions{});
    if (const auto& f = sim->setup_failure()) {
      std::fprintf(stderr, "%s: %s: %s%s%s\n", file.path().c_str(), f->kind.c_str(),
                   f->message.c_str(), f->hint.empty() ? "" : "; ", f->hint.c_str());
      return exit_usage;
    }
    const RunInfo& info = sim->info();
    std::printf("%s: valid scene '%s'\n", file.path().c_str(), file.scene().name.c_str());
    std::printf("  t_c:          %.6g\n", info.t_c);
    std::printf("  dt:           %.6g (dt/t_c = %.4g)\n", info.dt, info.dt_over_t_c);
    std::printf("  shortest mode: %s (half period %.6g)\n", info.time_step_mode.c_str(),
                info.time_step_period);
    std::printf("  contact laws: %s\n", info.contact_laws.c_str());
    std::printf("  discs:        %lld (%lld free)\n", static_cast<long long>(info.disc_count),
                static_cast<long long>(info.free_disc_count));
    std::printf("  stages:       %zu\n", file.scene().protocol.size());
    for (const auto& w : info.warnings) std::printf("  warning:      %s\n", w.c_str());
  } catch (const io::IoError& e) {
    std::fprintf(stderr, "shearcell: %s\n", e.what());
    return exit_io;
  }
  return exit_ok;
}

}  // namespace shearcell::cli
