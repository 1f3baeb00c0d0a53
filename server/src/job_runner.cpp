#include "shearcell/server/job_runner.h"

#include <filesystem>
#include <memory>
#include <sstream>

#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/run_recorder.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/json/scene_codec.h"
#include "shearcell/server/live_analysis.h"

namespace shearcell::server {
namespace {

// The engine reports to this observer; it records first (files), then tells the service.
class ForwardingObserver : public RunObserver {
 public:
  ForwardingObserver(const std::string& id, io::RunRecorder& recorder, LiveAnalysis& analysis,
                     JobListener& listener, CancelToken& cancel, std::int64_t skip)
      : id_(id),
        recorder_(recorder),
        analysis_(analysis),
        listener_(listener),
        cancel_(cancel),
        skip_(skip) {}

  void on_start(const RunInfo& info) override {
    recorder_.on_start(info);
    std::ostringstream line;
    line << "started: " << info.disc_count << " discs (" << info.free_disc_count
         << " free), dt=" << info.dt << ", t_c=" << info.t_c << ", dt/t_c=" << info.dt_over_t_c
         << ", laws " << info.contact_laws;
    listener_.on_log(id_, line.str());
  }
  void on_progress(const Progress& p) override {
    recorder_.on_progress(p);
    listener_.on_progress(id_, json::to_json(p));
  }
  void on_observables(const ObservableRecord& r) override {
    recorder_.on_observables(r);
    analysis_.add_record(r);
    last_ = r;
    nlohmann::json doc = json::to_json(r);
    if (!json::all_finite(doc)) {
      // Never write bare non-finite numbers: the run has failed (service.md).
      nonfinite_step_ = r.step;
      cancel_.request();
      return;
    }
    if (skip_ > 0) {
      --skip_;  // recomputed after a resume: already in the event log
      return;
    }
    listener_.on_observables(id_, doc);
  }
  void on_frame(const Frame& f) override {
    recorder_.on_frame(f);
    analysis_.add_frame(f, last_);
  }
  void on_checkpoint(const Snapshot& s) override { recorder_.on_checkpoint(s); }
  void on_contact_forces(const ObservableRecord& r, const std::vector<ContactForce>& f) override {
    recorder_.on_contact_forces(r, f);
    analysis_.add_contact_forces(r, f);
  }

  std::optional<std::int64_t> nonfinite_step() const { return nonfinite_step_; }

 private:
  const std::string& id_;
  io::RunRecorder& recorder_;
  LiveAnalysis& analysis_;
  JobListener& listener_;
  CancelToken& cancel_;
  std::int64_t skip_;
  ObservableRecord last_;
  std::optional<std::int64_t> nonfinite_step_;
};

Failure make_failure(std::string kind, std::string message, std::string hint = {}) {
  Failure f;
  f.kind = std::move(kind);
  f.message = std::move(message);
  f.hint = std::move(hint);
  return f;
}

}  // namespace

ObservableRecord JobRunner::record_from_json(const nlohmann::json& d) {
  ObservableRecord r;
  r.step = d.value("step", std::int64_t{0});
  r.time = d.value("time", 0.0);
  r.stage = d.value("stage", "");
  r.stage_index = d.value("stage_index", 0);
  r.interval_mean = d.value("kind", "instantaneous") == "interval_mean";
  r.for_each_scalar([&](const char* name, double& v) {
    if (d.contains(name) && d[name].is_number()) v = d[name].get<double>();
  });
  r.for_each_tensor([&](const char* name, Mat2& m) {
    if (!d.contains(name) || !d[name].is_array() || d[name].size() != 2) return;
    for (std::size_t i = 0; i < 2; ++i)
      for (std::size_t j = 0; j < 2; ++j)
        if (d[name][i].is_array() && d[name][i].size() == 2 && d[name][i][j].is_number())
          m[i][j] = d[name][i][j].get<double>();
  });
  return r;
}

RunOutcome JobRunner::run(const JobSpec& spec, JobListener& listener, CancelToken& cancel,
                          const std::atomic<bool>& interrupting, int threads) {
  RunOutcome out;
  namespace fs = std::filesystem;
  const std::string trajectory = (fs::path(spec.job_dir) / "trajectory.h5").string();
  const std::string checkpoint = (fs::path(spec.job_dir) / "checkpoint.h5").string();
  auto analysis = std::make_shared<LiveAnalysis>();
  try {
    EngineOptions options;
    options.threads = threads;
    options.progress_interval_s = 0.5;  // service.md: progress at least once a second
    options.checkpoint_on_cancel = true;

    std::unique_ptr<Simulation> sim;
    io::RecorderOptions rec;
    rec.trajectory_path = trajectory;
    rec.checkpoint_path = checkpoint;
    rec.scene_json = spec.scene_json;
    std::int64_t skip = 0;

    std::error_code ec;
    if (spec.resume && fs::exists(checkpoint, ec)) {
      Snapshot snap;
      try {
        snap = io::read_checkpoint(checkpoint);
      } catch (const std::exception& e) {
        out.failure = make_failure("interrupted",
                                   std::string("cannot resume from the checkpoint: ") + e.what(),
                                   "resubmit the scene");
        return out;
      }
      sim = Simulation::resume(spec.scene, snap, options);
      rec.resume_from = snap.cursor;
      const std::int64_t kept = snap.cursor.observables_written;
      skip = std::max<std::int64_t>(0, spec.logged_observables - kept);
      const auto feed = std::min<std::size_t>(
          spec.logged_records.size(), static_cast<std::size_t>(std::max<std::int64_t>(kept, 0)));
      for (std::size_t i = 0; i < feed; ++i) analysis->add_record(spec.logged_records[i]);
      listener.on_log(spec.id, "resumed from checkpoint at step " +
                                   std::to_string(snap.cursor.step) + " (" + std::to_string(kept) +
                                   " observable records kept)");
    } else {
      if (spec.resume) {
        fs::remove(trajectory, ec);
        // Deterministic engine: the records already logged are recomputed identically.
        skip = spec.logged_observables;
        listener.on_log(spec.id, "no checkpoint: restarted from the beginning");
      }
      if (!spec.packing_path.empty()) {
        Snapshot packing = io::read_checkpoint(spec.packing_path);
        sim = std::make_unique<Simulation>(spec.scene, packing, false, options);
      } else {
        sim = std::make_unique<Simulation>(spec.scene, options);
      }
    }
    if (!sim) {
      out.failure = make_failure("internal", "the engine did not build the simulation");
      return out;
    }
    if (sim->setup_failure()) {
      out.failure = *sim->setup_failure();
      return out;
    }
    listener.on_started(spec.id, analysis);
    io::RunRecorder recorder(spec.scene, rec, nullptr, nullptr);
    ForwardingObserver observer(spec.id, recorder, *analysis, listener, cancel, skip);
    RunResult result = sim->run(observer, cancel);
    recorder.finish();
    out.cursor = result.cursor;
    if (observer.nonfinite_step()) {
      out.kind = RunOutcome::Kind::failed;
      Failure f =
          make_failure("numerical_instability", "an observable record held a non-finite number",
                       "reduce integration.dt_fraction or check the stiffness");
      f.step = observer.nonfinite_step();
      out.failure = f;
      return out;
    }
    switch (result.status) {
      case RunStatus::succeeded:
        out.kind = RunOutcome::Kind::succeeded;
        // The final state, so that particles.from_job can start from this job.
        io::write_checkpoint(checkpoint, sim->snapshot(), spec.scene_json);
        break;
      case RunStatus::failed:
        out.kind = RunOutcome::Kind::failed;
        out.failure = result.failure.value_or(make_failure("internal", "the run failed"));
        break;
      case RunStatus::cancelled:
        out.kind =
            interrupting.load() ? RunOutcome::Kind::interrupted : RunOutcome::Kind::cancelled;
        break;
    }
  } catch (const std::exception& e) {
    out.kind = RunOutcome::Kind::failed;
    out.failure = make_failure("internal", e.what());
    return out;
  }
  if (out.kind == RunOutcome::Kind::succeeded || out.kind == RunOutcome::Kind::cancelled ||
      out.kind == RunOutcome::Kind::failed) {
    try {
      if (analysis->sheared_strain() > 0) out.summary = analysis->summary();
    } catch (const std::exception& e) {
      listener.on_log(spec.id, std::string("analysis failed: ") + e.what());
    }
  }
  return out;
}

}  // namespace shearcell::server
