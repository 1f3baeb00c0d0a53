// What the time step costs and buys: the integration presets (fast 0.05, balanced 0.02,
// accurate 0.005 of t_c) and larger fractions up to where the run stops, on
//  1. a head-on Hertz impact without damping, against the analytic contact duration,
//     maximum overlap and restitution 1 of physics.md;
//  2. the sheared packing of api/examples/quick_shear.json, sheared to strain 1 so that
//     every run reaches its critical state: wall time, and the
//     critical-state averages against those of the finest step, in units of their error bars
//     (chaos makes every step size follow its own trajectory: only a bias beyond the error
//     bars is a cost of the step).
// Prints a table; asserts nothing. usage: speed_accuracy [--fractions a,b,...]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.h"
#include "shearcell/analysis/run_analysis.h"

using namespace shearcell;

namespace {

std::vector<double> parse_fractions(int argc, char** argv) {
  std::vector<double> fractions = {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3};
  for (bench::FlagReader f(argc, argv, "usage: speed_accuracy [--fractions a,b,...]"); f.next();) {
    if (!f.is("--fractions")) f.unknown();
    fractions.clear();
    std::stringstream list(f.text());
    for (std::string item; std::getline(list, item, ',');) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (end == item.c_str() || *end != '\0' || !(v > 0) || !(v < 1))
        f.fail("'" + item + "' is not a dt_fraction in (0, 1)");
      fractions.push_back(v);
    }
  }
  return fractions;
}

Scene with_fraction(Scene scene, double fraction) {
  scene.integration.dt.reset();
  scene.integration.dt_fraction = fraction;
  scene.integration.preset = Preset::none;
  return scene;
}

// ---- 1. binary impact ----------------------------------------------------------------------

struct ImpactResult {
  RunStatus status = RunStatus::failed;
  std::string failure;
  double dt = 0, duration = 0, max_overlap = 0, restitution = 0;
};

/// The first contact of the pair: its start and end (overlap crossing zero, interpolated
/// between steps) and its largest overlap.
class OverlapTrace : public RunObserver {
 public:
  void on_frame(const Frame& f) override {
    const DiscState& d = f.discs;
    const double h = d.radius[0] + d.radius[1] - std::hypot(d.x[1] - d.x[0], d.y[1] - d.y[0]);
    const double crossing = t_prev + (f.time - t_prev) * h_prev / (h_prev - h);
    if (seen && start < 0 && h_prev <= 0 && h > 0) start = crossing;
    if (seen && start >= 0 && end < 0 && h_prev > 0 && h <= 0) end = crossing;
    max_h = std::max(max_h, h);
    seen = true;
    t_prev = f.time;
    h_prev = h;
  }
  bool seen = false;
  double t_prev = 0, h_prev = 0, max_h = 0, start = -1, end = -1;
};

ImpactResult impact(const Scene& base, double fraction) {
  Scene scene = with_fraction(base, fraction);
  scene.output.frames_every = Interval{IntervalUnit::steps, 1};
  scene.output.observables_every.reset();
  Simulation sim(scene);
  ImpactResult r;
  if (sim.setup_failure()) {
    r.failure = sim.setup_failure()->message;
    return r;
  }
  OverlapTrace trace;
  CancelToken cancel;
  const RunResult run = sim.run(trace, cancel);
  r.status = run.status;
  r.dt = run.info.dt;
  if (run.failure) r.failure = run.failure->message;
  const DiscState& d = sim.discs();
  const double approach = base.particles.discs[0].velocity[0] - base.particles.discs[1].velocity[0];
  r.restitution = (d.vx[1] - d.vx[0]) / approach;
  r.duration = trace.end - trace.start;
  r.max_overlap = trace.max_h;
  return r;
}

void impact_table(const std::vector<double>& fractions) {
  const Scene base =
      bench::load_scene("binary_impact.json",
                        bench::read_text(SHEARCELL_SOURCE_DIR "/api/examples/binary_impact.json"));
  // physics.md: K = k_n sqrt(R_ij), m = m_ij, v0 the approach speed.
  const auto& a = base.particles.discs[0];
  const auto& b = base.particles.discs[1];
  const double r_ij = a.radius * b.radius / (a.radius + b.radius);
  const double m_a = base.particles.density * std::numbers::pi * a.radius * a.radius;
  const double m_b = base.particles.density * std::numbers::pi * b.radius * b.radius;
  const double m = m_a * m_b / (m_a + m_b), k = base.contact.normal.stiffness * std::sqrt(r_ij);
  const double v0 = a.velocity[0] - b.velocity[0];
  const double h_max = std::pow(5 * m * v0 * v0 / (4 * k), 0.4);
  const double t_hertz = 2.94327 * h_max / v0;
  std::printf(
      "1. head-on Hertz impact (api/examples/binary_impact.json, undamped): analytic "
      "duration %.6g, maximum overlap %.6g, restitution 1\n",
      t_hertz, h_max);
  std::printf("   %-12s %-10s %-14s %-16s %-16s %-14s\n", "dt_fraction", "dt", "steps/contact",
              "duration error", "overlap error", "1 - e");
  for (double f : fractions) {
    const ImpactResult r = impact(base, f);
    if (r.status != RunStatus::succeeded) {
      std::printf("   %-12g stopped: %s\n", f, r.failure.c_str());
      continue;
    }
    std::printf("   %-12g %-10.3g %-14.1f %-+16.2e %-+16.2e %-+14.2e\n", f, r.dt, t_hertz / r.dt,
                r.duration / t_hertz - 1, r.max_overlap / h_max - 1, 1 - r.restitution);
  }
}

// ---- 2. sheared packing --------------------------------------------------------------------

constexpr double kShearStrain = 1.0;

class AnalysisFeed : public RunObserver {
 public:
  explicit AnalysisFeed(analysis::RunAnalysis& a) : analysis_(a) {}
  void on_observables(const ObservableRecord& r) override { analysis_.add_record(r); }
  void on_contact_forces(const ObservableRecord& r, const std::vector<ContactForce>& f) override {
    analysis_.add_contact_forces(r, f);
  }
  bool wants_contact_forces() const override { return true; }

 private:
  analysis::RunAnalysis& analysis_;
};

struct ShearResult {
  double fraction = 0, seconds = 0;
  std::int64_t steps = 0;
  std::string failure;
  analysis::AnalysisSummary summary;
};

ShearResult shear(const Scene& base, double fraction) {
  ShearResult r;
  r.fraction = fraction;
  const Scene scene = with_fraction(base, fraction);
  analysis::RunAnalysis analysis;
  AnalysisFeed feed(analysis);
  CancelToken cancel;
  const auto t0 = std::chrono::steady_clock::now();
  Simulation sim(scene);
  if (sim.setup_failure()) {
    r.failure = sim.setup_failure()->message;
    return r;
  }
  const RunResult run = sim.run(feed, cancel);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps = run.cursor.step;
  if (run.status != RunStatus::succeeded)
    r.failure = run.failure ? run.failure->message : "did not finish";
  else
    r.summary = analysis.finish();
  return r;
}

void shear_table(const std::vector<double>& fractions) {
  const std::string path = SHEARCELL_SOURCE_DIR "/api/examples/quick_shear.json";
  Scene base = bench::load_scene(path, bench::read_text(path));
  for (auto& stage : base.protocol)
    if (stage.kind == StageKind::shear) stage.strain = kShearStrain;
  const std::vector<std::string> names = {"mu_star_bulk", "q_over_p", "solid_fraction",
                                          "coordination"};
  std::vector<ShearResult> results;
  for (double f : fractions) results.push_back(shear(base, f));
  const ShearResult* reference = nullptr;
  for (const auto& r : results)
    if (r.failure.empty() && r.summary.window.reached) {
      reference = &r;
      break;
    }
  std::printf(
      "\n2. sheared packing (api/examples/quick_shear.json, 256 discs, sheared to %g), "
      "critical-state means; (d) = difference from dt_fraction %g in units of the "
      "combined error bar (3 standard errors)\n",
      kShearStrain, reference ? reference->fraction : 0.0);
  std::printf("   %-12s %-9s %-10s", "dt_fraction", "wall s", "steps");
  for (const auto& n : names) std::printf(" %-24s", n.c_str());
  std::printf("\n");
  for (const auto& r : results) {
    if (!r.failure.empty()) {
      std::printf("   %-12g stopped: %s\n", r.fraction, r.failure.c_str());
      continue;
    }
    std::printf("   %-12g %-9.2f %-10lld", r.fraction, r.seconds, static_cast<long long>(r.steps));
    if (!r.summary.window.reached) {
      std::printf(" no critical state: %s\n", r.summary.window.reason.c_str());
      continue;
    }
    for (const auto& n : names) {
      const auto& e = r.summary.averages.at(n);
      char cell[64];
      if (reference && &r != reference) {
        const auto& ref = reference->summary.averages.at(n);
        const double bar = std::hypot(e.error, ref.error);
        std::snprintf(cell, sizeof cell, "%.4f±%.4f (%+.1f)", e.mean, e.error,
                      bar > 0 ? (e.mean - ref.mean) / bar : 0.0);
      } else {
        std::snprintf(cell, sizeof cell, "%.4f±%.4f", e.mean, e.error);
      }
      std::printf(" %-24s", cell);
    }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<double> fractions = parse_fractions(argc, argv);
  impact_table(fractions);
  shear_table(fractions);
  return 0;
}
