// Particle-steps per second of the shear stage of a scene (default: the standard benchmark
// scene, the LAMMPS-equivalent api/examples/lees_edwards_benchmark.json), for the full
// contact model, for Hertz + tangential (LAMMPS gran/hertz/history) and for the frictionless
// one, optionally on a k x k replica of the packing. Prints the median of --repeat runs, in
// wall time and in CPU time of the process (steadier on a shared machine).
// scripts/bench_vs_lammps.sh runs LAMMPS beside it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.h"

using namespace shearcell;

namespace {

struct Options {
  std::string scene = SHEARCELL_SOURCE_DIR "/api/examples/lees_edwards_benchmark.json";
  std::int64_t steps = 20000;
  int repeat = 3;
  int replicate = 1;
  int threads = 1;
  std::vector<std::string> models = {"full", "frictionless"};
};

Options parse(int argc, char** argv) {
  Options o;
  for (bench::FlagReader f(argc, argv,
                           "usage: core_throughput [--scene FILE] [--steps N] [--repeat R] "
                           "[--replicate K] [--threads T] "
                           "[--model full|hertz_tangential|frictionless]");
       f.next();) {
    if (f.is("--scene"))
      o.scene = f.text();
    else if (f.is("--steps"))
      o.steps = f.count();
    else if (f.is("--repeat"))
      o.repeat = f.small_count();
    else if (f.is("--replicate"))
      o.replicate = f.small_count();
    else if (f.is("--threads"))
      o.threads = f.small_count();
    else if (f.is("--model")) {
      o.models = {f.text()};
      if (o.models[0] != "full" && o.models[0] != "hertz_tangential" &&
          o.models[0] != "frictionless")
        f.fail("--model is full, hertz_tangential or frictionless, not '" + o.models[0] + "'");
    } else {
      f.unknown();
    }
  }
  return o;
}

/// Copies the packing k x k times side by side (fresh springs: the replica starts unsheared),
/// numbered along a Z-curve.
/// The arrays are sized once: grown disc by disc they would hold up to twice their size,
/// which the peak memory of a million discs would count.
Snapshot replicate(const Snapshot& s, int k) {
  Snapshot out = s;
  if (k <= 1) return out;
  const std::size_t n = s.discs.size();
  out.discs = DiscState{};
  out.discs.resize(n * static_cast<std::size_t>(k) * static_cast<std::size_t>(k));
  DiscState& d = out.discs;
  std::size_t j = 0;
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (std::size_t i = 0; i < n; ++i, ++j) {
        d.x[j] = s.discs.x[i] + a * s.cell.lx;
        d.y[j] = s.discs.y[i] + b * s.cell.ly;
        d.radius[j] = s.discs.radius[i];
        d.kind[j] = s.discs.kind[i];
        d.id[j] = static_cast<std::int64_t>(j);
        d.mass[j] = s.discs.mass[i];
        d.inertia[j] = s.discs.inertia[i];
        d.inv_mass[j] = s.discs.inv_mass[i];
        d.inv_inertia[j] = s.discs.inv_inertia[i];
        d.vx[j] = s.discs.vx[i];
        d.vy[j] = s.discs.vy[i];
        d.omega[j] = s.discs.omega[i];
      }
  out.springs.clear();
  out.cell.lx *= k;
  out.cell.ly *= k;
  // Numbered along a Z-curve as a generated packing is: tiles that repeat one numbering
  // repeat one sequence of contacts, which ran 1.55 times as fast on one thread as the same
  // tiles each numbered in its own random order (2.03e7 against 1.31e7 particle-steps per
  // CPU s at 16384 discs, 2026-12-23) and as fast as no packing a user has.
  if (std::all_of(d.kind.begin(), d.kind.end(), [](DiscKind c) { return c == DiscKind::free; })) {
    double mean_r = 0;
    for (const double r : d.radius) mean_r += r / static_cast<double>(d.size());
    d.renumber_along_z_curve(d.size(), 2 * mean_r, 0);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  const Scene scene = bench::load_scene(opt.scene, bench::read_text(opt.scene));
  CancelToken cancel;
  EngineOptions engine;
  engine.threads = opt.threads;
  // 1. Prepare the packing with the scene's stages before its shear stage.
  const bench::PreparedPacking prepared = bench::prepare_packing(scene, engine);
  Stage shear_stage = prepared.shear;
  const std::size_t discs =
      prepared.packing.discs.size() * static_cast<std::size_t>(opt.replicate * opt.replicate);
  std::printf("scene %s: %zu discs after %dx%d replication, prepared in %.2f s (%lld steps)\n",
              scene.name.c_str(), discs, opt.replicate, opt.replicate, prepared.seconds,
              static_cast<long long>(prepared.steps));

  // 2. Time the shear stage, per contact model.
  for (const auto& model : opt.models) {
    Scene run = scene;
    shear_stage.strain.reset();
    shear_stage.steps = opt.steps;
    run.protocol = {shear_stage};
    run.output = {};
    run.output.observables_every = Interval{IntervalUnit::steps, 1e12};
    if (model != "full") {
      run.contact.rolling.reset();
      run.contact.rotation_threshold.reset();
    }
    if (model == "frictionless") run.contact.tangential.reset();
    std::vector<double> seconds, cpu_seconds;
    for (int r = 0; r < opt.repeat; ++r) {
      // Replicated afresh and moved in, so that the peak memory is the engine's alone.
      Simulation sim(run, replicate(prepared.packing, opt.replicate), true, engine);
      struct Discard : RunObserver {
        bool wants_snapshots() const override { return false; }
      } none;
      const auto a = std::chrono::steady_clock::now();
      const std::clock_t cpu_a = std::clock();
      const RunResult res = sim.run(none, cancel);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
      cpu_seconds.push_back(double(std::clock() - cpu_a) / CLOCKS_PER_SEC);
      if (res.status != RunStatus::succeeded) {
        std::fprintf(stderr, "%s run failed: %s\n", model.c_str(),
                     res.failure ? res.failure->message.c_str() : "");
        return 1;
      }
    }
    const double median = bench::median(seconds);
    const double cpu = bench::median(cpu_seconds);
    const double work = double(discs) * double(opt.steps);
    std::printf(
        "shearcell %-16s N=%zu steps=%lld threads=%d: median %.3f s of %d (cpu %.3f s, %.3e "
        "per cpu-s), %.3e particle-steps/s\n",
        model.c_str(), discs, static_cast<long long>(opt.steps), opt.threads, median, opt.repeat,
        cpu, work / cpu, work / median);
  }
  return 0;
}
