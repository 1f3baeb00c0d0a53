// shearcell info FILE: what a trajectory or checkpoint holds.
#include <cstdio>

#include "command_line.h"
#include "commands.h"
#include "exit_code.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/trajectory_writer.h"

namespace shearcell::cli {

const char* const info_usage =
    "usage: shearcell info FILE\n"
    "\n"
    "Describes a trajectory (.h5) or a checkpoint (.ckpt) written by shearcell: the scene,\n"
    "the code version, discs, frames, observable records, time step. A trajectory whose\n"
    "writer is still running or was killed is read up to its last complete frame.\n";

int info_command(const std::vector<std::string>& args) {
  const CommandLine cl(args, {}, {"--help"});
  if (cl.flag("--help")) {
    std::fputs(info_usage, stdout);
    return exit_ok;
  }
  if (cl.positionals().size() != 1) throw UsageError("info takes exactly one FILE");
  try {
    std::fputs(io::describe_file(cl.positionals()[0]).c_str(), stdout);
  } catch (const io::IoError& e) {
    std::fprintf(stderr, "shearcell: %s\n", e.what());
    return exit_io;
  }
  return exit_ok;
}

}  // namespace shearcell::cli
