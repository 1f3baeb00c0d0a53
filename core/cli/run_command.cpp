// shearcell run SCENE.json --out FILE.h5: runs a scene to its end, recording the
// trajectory and checkpoints; the summary JSON goes to stdout, progress to stderr.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "command_line.h"
#include "commands.h"
#include "exit_code.h"
#include "progress_bar.h"
#include "run_monitor.h"
#include "scene_file.h"
#include "shearcell/analysis/run_analysis.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/json/scene_codec.h"
#include "shearcell/run/run_recorder.h"
#include "shearcell/run/simulation_factory.h"
#include "signal_cancel.h"

namespace shearcell::cli {

const char* const run_usage =
    "usage: shearcell run SCENE.json --out FILE.h5 [--threads N] [--checkpoint FILE]\n"
    "       shearcell run SCENE.json --resume FILE.h5 [--threads N] [--checkpoint FILE]\n"
    "\n"
    "Runs the scene's protocol to its end. The trajectory (H5MD, HDF5) goes to FILE.h5,\n"
    "checkpoints (on the scene's output.checkpoint_every schedule, on Ctrl-C and at the\n"
    "end) to FILE.h5.ckpt unless --checkpoint says otherwise. Progress is shown on stderr\n"
    "(a bar on a terminal, a line every ~5 s otherwise); the summary (run info, final\n"
    "observables, critical-state analysis, status) is printed as JSON on stdout.\n"
    "\n"
    "Options:\n"
    "  --out FILE.h5        trajectory to write (created, or replaced)\n"
    "  --resume FILE.h5     continue a cancelled or crashed run from its checkpoint; the\n"
    "                       trajectory is truncated to the checkpoint and appended to, and\n"
    "                       the result equals that of an uninterrupted run\n"
    "  --checkpoint FILE    checkpoint file (default: the trajectory's name + .ckpt)\n"
    "  --threads N          threads for the step (default 0: chosen from the disc count,\n"
    "                       1 below 16384 discs, and 1 for discs listed in an order that\n"
    "                       would make the threads share most contacts; the result does\n"
    "                       not depend on it)\n"
    "  --stop-after-steps N stop as on Ctrl-C once N steps are done (checkpointed; resume\n"
    "                       with --resume); for splitting long runs and for tests\n"
    "\n"
    "Relative particles.from_file paths resolve against the scene file's folder.\n"
    "Ctrl-C (SIGINT) or SIGTERM stops at the next step, writes a checkpoint and exits 130;\n"
    "a second Ctrl-C kills at once.\n";

namespace {

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string shell_quoted(const std::string& s) {
  if (s.find_first_of(" \t'\"\\$") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

int run_command(const std::vector<std::string>& args) {
  const CommandLine cl(
      args, {"--out", "--resume", "--checkpoint", "--threads", "--stop-after-steps"}, {"--help"});
  if (cl.flag("--help")) {
    std::fputs(run_usage, stdout);
    return exit_ok;
  }
  if (cl.positionals().size() != 1) throw UsageError("run takes exactly one SCENE.json");
  const auto resume_path = cl.value("--resume");
  auto out = cl.value("--out");
  if (resume_path && out && *out != *resume_path) {
    throw UsageError(
        "--resume continues the trajectory it names; --out, if given, must be "
        "the same file");
  }
  if (!out) out = resume_path;
  if (!out) throw UsageError("--out FILE.h5 is required");
  const std::string checkpoint = cl.value("--checkpoint").value_or(*out + ".ckpt");
  EngineOptions options;
  options.threads = static_cast<int>(cl.integer("--threads", 0, 1024).value_or(0));
  const auto stop_after =
      cl.integer("--stop-after-steps", 1, std::numeric_limits<long long>::max());

  const SceneFile file(cl.positionals()[0]);
  if (file.report_if_unusable()) return exit_usage;
  const Scene& scene = file.scene();
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  if (tty) options.progress_interval_s = 0.25;

  std::optional<Snapshot> resume;
  std::unique_ptr<Simulation> sim;
  try {
    if (resume_path) {
      std::string stored;
      resume = io::read_checkpoint(checkpoint, &stored);
      const auto a = nlohmann::json::parse(stored, nullptr, false);
      const auto b = nlohmann::json::parse(file.text(), nullptr, false);
      if (a != b) {
        std::fprintf(stderr,
                     "shearcell: checkpoint '%s' was written for another scene than '%s'; "
                     "resume with the scene the run started with\n",
                     checkpoint.c_str(), file.path().c_str());
        return exit_usage;
      }
    }
    sim = run::make_simulation(
        scene, resume ? run::PackingSource::resuming(*resume) : run::PackingSource::of(scene),
        options);
  } catch (const io::IoError& e) {
    std::fprintf(stderr, "shearcell: %s\n", e.what());
    return exit_io;
  }
  if (const auto& f = sim->setup_failure()) {
    std::fprintf(stderr, "shearcell: %s: %s: %s%s%s\n", file.path().c_str(), f->kind.c_str(),
                 f->message.c_str(), f->hint.empty() ? "" : "; ", f->hint.c_str());
    return f->kind == "invalid_scene" ? exit_usage : exit_run_failed;
  }
  {
    const RunInfo& info = sim->info();
    std::fprintf(stderr,
                 "shearcell: dt %.4g (dt/t_c %.3g); shortest mode %s, half period %.4g "
                 "(dt/period %.3g)\n",
                 info.dt, info.dt_over_t_c, info.time_step_mode.c_str(), info.time_step_period,
                 info.time_step_period > 0 ? info.dt / info.time_step_period : 0.0);
  }

  CancelToken cancel;
  ProgressBar bar(stderr, tty);
  RunMonitor monitor(bar, cancel, stop_after);
  analysis::RunAnalysis analysis(analysis::analysis_options_for(scene));
  run::RecorderOptions rec;
  rec.trajectory_path = *out;
  rec.checkpoint_path = checkpoint;
  rec.scene_json = file.text();
  if (resume) rec.resume_from = resume->cursor;
  run::RunRecorder recorder(scene, rec, &monitor, &analysis);

  const auto started = std::chrono::steady_clock::now();
  RunResult result;
  try {
    const SignalCancel signals(cancel);
    result = sim->run(recorder, cancel);
    recorder.finish();
  } catch (const io::IoError& e) {
    bar.finish();
    std::fprintf(stderr, "shearcell: %s\n", e.what());
    return exit_io;
  }
  bar.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  nlohmann::ordered_json summary;  // in the order a reader scans it: status first
  summary["status"] = to_string(result.status);
  summary["scene"] = scene.name;
  summary["trajectory"] = *out;
  summary["checkpoint"] = checkpoint;
  summary["info"] = json::to_json(result.info);
  summary["steps"] = result.cursor.step;
  summary["time"] = result.cursor.time;
  summary["strain"] = result.cursor.strain;
  summary["wall_seconds"] = wall;
  summary["state_hash"] = hex(sim->state_hash());
  summary["observables"] =
      json::to_json(monitor.last_record() ? *monitor.last_record() : sim->measure());
  summary["analysis"] = analysis::to_json(analysis.finish());
  if (result.failure) summary["failure"] = json::to_json(*result.failure);
  summary["diagnostics"] = json::to_json(result.diagnostics);
  summary["warnings"] = json::warnings_json(result.diagnostics);
  for (const auto& w : result.diagnostics.warnings)
    std::fprintf(stderr, "shearcell: warning (%s): %s; change %s\n", w.code.c_str(),
                 w.message.c_str(), w.parameter.c_str());
  const std::string resume_cmd =
      "shearcell run " + shell_quoted(file.path()) + " --resume " + shell_quoted(*out) +
      (cl.value("--checkpoint") ? " --checkpoint " + shell_quoted(checkpoint) : "");
  if (result.status == RunStatus::cancelled) summary["resume_command"] = resume_cmd;
  std::printf("%s\n", summary.dump(2).c_str());

  switch (result.status) {
    case RunStatus::succeeded:
      std::fprintf(stderr, "shearcell: done: %lld steps in %s; trajectory %s, checkpoint %s\n",
                   static_cast<long long>(result.cursor.step),
                   ProgressBar::format_duration(wall).c_str(), out->c_str(), checkpoint.c_str());
      return exit_ok;
    case RunStatus::cancelled:
      std::fprintf(stderr,
                   "shearcell: %s at step %lld (strain %.4g); checkpoint written to %s\n"
                   "  resume with: %s\n",
                   monitor.stopped_by_limit() ? "stopped" : "cancelled",
                   static_cast<long long>(result.cursor.step), result.cursor.strain,
                   checkpoint.c_str(), resume_cmd.c_str());
      return exit_cancelled;
    case RunStatus::failed: {
      const Failure f = result.failure.value_or(Failure{"internal", "no diagnostic", {}, {}, ""});
      std::fprintf(stderr, "shearcell: run failed (%s): %s\n", f.kind.c_str(), f.message.c_str());
      if (f.step) std::fprintf(stderr, "  at step %lld\n", static_cast<long long>(*f.step));
      if (f.disc) std::fprintf(stderr, "  disc %lld\n", static_cast<long long>(*f.disc));
      if (!f.hint.empty()) std::fprintf(stderr, "  hint: %s\n", f.hint.c_str());
      std::fprintf(stderr, "  the trajectory %s holds everything up to the failure\n",
                   out->c_str());
      return exit_run_failed;
    }
  }
  return exit_run_failed;
}

}  // namespace shearcell::cli
