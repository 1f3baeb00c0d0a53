// Cost of recording a run: the shear stage of the 1024-disc example scene (default
// api/examples/paper_walls.json, frames every 0.05 strain with contacts, observables every
// 0.002) for a fixed number of steps, once with an observer that drops everything and once
// with the RunRecorder writing the H5MD trajectory, the observables and the analysis.
// Prints the median of --repeat runs of each and the overhead in percent (target <= 5%).
#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.h"
#include "shearcell/analysis/run_analysis.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/run/run_recorder.h"

using namespace shearcell;

namespace {

struct Options {
  std::string scene = SHEARCELL_SOURCE_DIR "/api/examples/paper_walls.json";
  std::int64_t steps = 150000;
  int repeat = 3;
  int threads = 1;
  std::string dir = "/tmp";
};

Options parse(int argc, char** argv) {
  Options o;
  for (bench::FlagReader f(argc, argv,
                           "usage: trajectory_overhead [--scene FILE] [--steps N] [--repeat R] "
                           "[--threads T] [--dir DIR]");
       f.next();) {
    if (f.is("--scene"))
      o.scene = f.text();
    else if (f.is("--steps"))
      o.steps = f.count();
    else if (f.is("--repeat"))
      o.repeat = f.small_count();
    else if (f.is("--threads"))
      o.threads = f.small_count();
    else if (f.is("--dir"))
      o.dir = f.text();
    else
      f.unknown();
  }
  return o;
}

class CountFrames : public RunObserver {
 public:
  void on_frame(const Frame&) override { ++frames; }
  void on_observables(const ObservableRecord&) override { ++records; }
  int frames = 0, records = 0;
};

/// CPU time of this thread (user + system): on a loaded machine (other builds, other
/// runs) wall-clock differences of a few percent drown in scheduling noise, CPU time less so.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Times every callback of the observer it wraps: the recorder's own cost, free of the
/// run-to-run noise of the engine (a busy 2-core machine varies by several percent).
class Timed : public RunObserver {
 public:
  explicit Timed(RunObserver& inner) : inner_(inner) {}
  void on_start(const RunInfo& i) override {
    time([&] { inner_.on_start(i); });
  }
  void on_progress(const Progress& p) override {
    time([&] { inner_.on_progress(p); });
  }
  void on_observables(const ObservableRecord& r) override {
    time([&] { inner_.on_observables(r); });
  }
  void on_frame(const Frame& f) override {
    time([&] { inner_.on_frame(f); });
  }
  void on_checkpoint(const Snapshot& s) override {
    time([&] { inner_.on_checkpoint(s); });
  }
  void on_contact_forces(const ObservableRecord& r, const std::vector<ContactForce>& f) override {
    time([&] { inner_.on_contact_forces(r, f); });
  }
  bool wants_contact_forces() const override { return inner_.wants_contact_forces(); }
  double seconds = 0, cpu_seconds = 0;

 private:
  template <class F>
  void time(F&& f) {
    const auto a = std::chrono::steady_clock::now();
    const double c = thread_cpu_seconds();
    f();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
    cpu_seconds += thread_cpu_seconds() - c;
  }
  RunObserver& inner_;
};

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  io::keep_freed_memory_in_process();  // as the shearcell program does
  const std::string text = bench::read_text(opt.scene);
  const Scene scene = bench::load_scene(opt.scene, text);
  EngineOptions engine;
  engine.threads = opt.threads;
  CancelToken cancel;

  // 1. The packing: the scene's stages before its shear stage, once.
  const bench::PreparedPacking prepared = bench::prepare_packing(scene, engine);
  Stage shear = prepared.shear;
  std::printf("scene %s: %zu discs, prepared in %.1f s (%lld steps)\n", scene.name.c_str(),
              prepared.packing.discs.size(), prepared.seconds,
              static_cast<long long>(prepared.steps));

  // 2. The shear stage for a fixed number of steps, with the scene's output schedule.
  Scene run = scene;
  shear.strain.reset();
  shear.until = {};  // a fixed number of steps, never cut short by the critical state
  shear.steps = opt.steps;
  run.protocol = {shear};
  const std::string path = opt.dir + "/trajectory_overhead_" + std::to_string(::getpid()) + ".h5";
  std::vector<double> bare, recorded, in_recorder, in_recorder_cpu, bare_cpu, recorded_cpu;
  CountFrames counts;
  for (int r = 0; r < opt.repeat; ++r) {
    for (int with_recorder = 0; with_recorder < 2; ++with_recorder) {
      Simulation sim(run, prepared.packing, false, engine);
      analysis::RunAnalysis analysis;
      run::RecorderOptions ro;
      ro.trajectory_path = path;
      ro.scene_json = text;
      CountFrames local;
      run::RunRecorder recorder(run, ro, &local, &analysis);
      Timed timed(recorder);
      RunObserver none;
      const auto a = std::chrono::steady_clock::now();
      const double cpu0 = thread_cpu_seconds();
      const RunResult res = with_recorder ? sim.run(timed, cancel) : sim.run(none, cancel);
      if (with_recorder) {
        const auto f = std::chrono::steady_clock::now();
        const double c = thread_cpu_seconds();
        recorder.finish();
        timed.seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - f).count();
        timed.cpu_seconds += thread_cpu_seconds() - c;
        in_recorder.push_back(timed.seconds);
        in_recorder_cpu.push_back(timed.cpu_seconds);
      }
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      const double cpu = thread_cpu_seconds() - cpu0;
      (with_recorder ? recorded_cpu : bare_cpu).push_back(cpu);
      if (res.status != RunStatus::succeeded) {
        std::fprintf(stderr, "run failed: %s\n", res.failure ? res.failure->message.c_str() : "");
        return 1;
      }
      (with_recorder ? recorded : bare).push_back(s);
      std::printf("  run %d %s: %.3f s wall, %.3f s cpu\n", r + 1,
                  with_recorder ? "with recorder   " : "without recorder", s, cpu);
      std::fflush(stdout);
      if (with_recorder) counts = local;
    }
  }
  std::remove(path.c_str());
  const double b = bench::median(bare), w = bench::median(recorded);
  std::printf("%lld shear steps, %d frames, %d observable records per run, threads=%d\n",
              static_cast<long long>(opt.steps), counts.frames, counts.records, opt.threads);
  const double bc = bench::median(bare_cpu), wc = bench::median(recorded_cpu);
  std::printf("without recorder: median %.3f s wall, %.3f s cpu, of %d\n", b, bc, opt.repeat);
  std::printf("with recorder:    median %.3f s wall, %.3f s cpu, of %d\n", w, wc, opt.repeat);
  std::printf("overhead:         %.2f %% wall, %.2f %% cpu (difference of the medians)\n",
              100.0 * (w - b) / b, 100.0 * (wc - bc) / bc);
  std::printf("in the recorder:  median %.3f s wall = %.2f %% of the bare run's wall time\n",
              bench::median(in_recorder), 100.0 * bench::median(in_recorder) / b);
  std::printf(
      "                  median %.3f s cpu  = %.2f %% of the bare run's cpu time "
      "(its callbacks, timed: the figure to trust on a busy machine)\n",
      bench::median(in_recorder_cpu), 100.0 * bench::median(in_recorder_cpu) / bc);
  return 0;
}
