// shearcell: run, validate and inspect 2D DEM shear scenes from the command line.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "command_line.h"
#include "commands.h"
#include "exit_code.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/version.h"

namespace {

const char* const main_usage =
    "usage: shearcell COMMAND [ARGS]\n"
    "\n"
    "Commands:\n"
    "  run SCENE.json --out FILE.h5   run a scene, write its trajectory and checkpoints\n"
    "  validate SCENE.json            check a scene; print t_c, dt and the contact laws\n"
    "  info FILE                      describe a trajectory or a checkpoint\n"
    "\n"
    "  shearcell COMMAND --help       options of a command\n"
    "  shearcell --version            the version of this build\n"
    "\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace shearcell::cli;
  shearcell::io::keep_freed_memory_in_process();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(main_usage, stderr);
    std::fputs(exit_codes_help, stderr);
    return exit_usage;
  }
  const std::string command = args.front();
  args.erase(args.begin());
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(main_usage, stdout);
    std::fputs(exit_codes_help, stdout);
    return exit_ok;
  }
  if (command == "--version") {
    std::printf("shearcell %s\n", shearcell::version_string());
    return exit_ok;
  }
  const char* usage = command == "run"        ? run_usage
                      : command == "validate" ? validate_usage
                      : command == "info"     ? info_usage
                                              : nullptr;
  if (!usage) {
    std::fprintf(stderr, "shearcell: unknown command '%s'\n\n%s", command.c_str(), main_usage);
    return exit_usage;
  }
  try {
    if (command == "run") return run_command(args);
    if (command == "validate") return validate_command(args);
    return info_command(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shearcell %s: %s\n\n%s\n%s", command.c_str(), e.what(), usage,
                 exit_codes_help);
    return exit_usage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shearcell %s: internal error: %s\n", command.c_str(), e.what());
    return exit_run_failed;
  }
}
