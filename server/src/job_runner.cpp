#include "shearcell/server/job_runner.h"

#include <sys/statvfs.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>

#include "shearcell/analysis/run_analysis.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/json/scene_codec.h"
#include "shearcell/run/run_recorder.h"
#include "shearcell/run/simulation_factory.h"
#include "shearcell/server/durable_file.h"
#include "shearcell/server/failure_kind.h"

namespace shearcell::server {
namespace {

// The engine reports to this observer; it records first (files and the analysis, both
// through the recorder), then tells the service.
class ForwardingObserver : public RunObserver {
 public:
  ForwardingObserver(const JobSpec& spec, run::RunRecorder& recorder, JobListener& listener,
                     CancelToken& cancel, std::int64_t skip)
      : id_(spec.id),
        spec_(spec),
        recorder_(recorder),
        listener_(listener),
        cancel_(cancel),
        skip_(skip) {}

  void on_start(const RunInfo& info) override {
    recorder_.on_start(info);
    std::ostringstream line;
    line << "started: " << info.disc_count << " discs (" << info.free_disc_count
         << " free), dt=" << info.dt << ", t_c=" << info.t_c << ", dt/t_c=" << info.dt_over_t_c
         << ", shortest mode " << info.time_step_mode << " (half period " << info.time_step_period
         << ", dt/period=" << (info.time_step_period > 0 ? info.dt / info.time_step_period : 0)
         << ")"
         << ", laws " << info.contact_laws;
    listener_.on_log(id_, line.str());
    for (const auto& w : info.warnings) listener_.on_log(id_, "warning: " + w);
  }
  void on_progress(const Progress& p) override {
    recorder_.on_progress(p);
    listener_.on_progress(id_, json::to_json(p));
    check_limits(p.step);
  }
  void on_observables(const ObservableRecord& r) override {
    recorder_.on_observables(r);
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
  void on_frame(const Frame& f) override { recorder_.on_frame(f); }
  void on_checkpoint(const Snapshot& s) override { recorder_.on_checkpoint(s); }
  void on_contact_forces(const ObservableRecord& r, const std::vector<ContactForce>& f) override {
    recorder_.on_contact_forces(r, f);
  }
  bool wants_contact_forces() const override { return recorder_.wants_contact_forces(); }
  bool stage_may_end(const ObservableRecord& r) override { return recorder_.stage_may_end(r); }

  std::optional<std::int64_t> nonfinite_step() const { return nonfinite_step_; }
  const std::optional<Failure>& limit_failure() const { return limit_failure_; }

 private:
  // Progress comes about twice a second: the wall clock is checked each time, the store's
  // size (a directory walk) at most every two seconds.
  void check_limits(std::int64_t step) {
    if (limit_failure_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - started_).count();
    if (spec_.max_seconds > 0 && elapsed > spec_.max_seconds) {
      limit_failure_ = make_failure(
          FailureKind::resource_limit,
          "the job ran for " + std::to_string(static_cast<long long>(elapsed)) +
              " s, beyond the service's wall-clock limit of " +
              std::to_string(static_cast<long long>(spec_.max_seconds)) + " s (--max-job-seconds)",
          "shorten the protocol, or resubmit from this job's packing (particles.from_job)");
    } else if (spec_.max_disk > 0 && now - last_disk_check_ >= std::chrono::seconds(2)) {
      last_disk_check_ = now;
      const std::uint64_t used = DurableFile::tree_size(spec_.store_dir);
      if (used > spec_.max_disk)
        limit_failure_ = make_failure(
            FailureKind::resource_limit,
            "the job store reached " + std::to_string(used) +
                " bytes while this job wrote, beyond "
                "--max-disk " +
                std::to_string(spec_.max_disk),
            "delete finished jobs (DELETE /v1/jobs/{id}), write frames less often, or raise "
            "--max-disk");
    }
    if (limit_failure_) {
      limit_failure_->step = step;
      cancel_.request();
    }
  }

  const std::string& id_;
  const JobSpec& spec_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_disk_check_ = started_;
  std::optional<Failure> limit_failure_;
  run::RunRecorder& recorder_;
  JobListener& listener_;
  CancelToken& cancel_;
  std::int64_t skip_;
  std::optional<std::int64_t> nonfinite_step_;
};

// A write failed because the disk is full (the store says so, or HDF5 failed on a disk
// with less than a megabyte left): a resource limit, not an internal error.
bool disk_full(const std::string& dir, const std::exception& e) {
  if (const auto* store = dynamic_cast<const StoreError*>(&e))
    return store->os_error() == ENOSPC || store->os_error() == EDQUOT;
  struct statvfs fs {};
  if (::statvfs(dir.c_str(), &fs) != 0) return false;
  return static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize) < 1048576.0;
}

}  // namespace

RunOutcome JobRunner::run(const JobSpec& spec, JobListener& listener, CancelToken& cancel,
                          const std::atomic<bool>& interrupting, int threads) {
  RunOutcome out;
  namespace fs = std::filesystem;
  const std::string trajectory = (fs::path(spec.job_dir) / "trajectory.h5").string();
  const std::string checkpoint = (fs::path(spec.job_dir) / "checkpoint.h5").string();
  // Shared with the HTTP threads (GET .../analysis while the job runs); RunAnalysis
  // serialises its calls itself.
  auto live = std::make_shared<analysis::RunAnalysis>(analysis::analysis_options_for(spec.scene));
  RunDiagnostics diagnostics;
  try {
    EngineOptions options;
    options.threads = threads;
    options.progress_interval_s = 0.5;  // service.md: progress at least once a second
    options.checkpoint_on_cancel = true;

    std::unique_ptr<Simulation> sim;
    run::RecorderOptions rec;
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
        out.failure = make_failure(FailureKind::interrupted,
                                   std::string("cannot resume from the checkpoint: ") + e.what(),
                                   "resubmit the scene");
        return out;
      }
      sim = run::make_simulation(spec.scene, run::PackingSource::resuming(snap), options);
      rec.resume_from = snap.cursor;
      const std::int64_t kept = snap.cursor.observables_written;
      skip = std::max<std::int64_t>(0, spec.logged_observables - kept);
      // The analysis is rebuilt by the recorder's on_start: records and frames from the
      // trajectory, contact-force histograms from this checkpoint.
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
      // particles.from_job was resolved to a file of that job (spec.packing_path).
      const run::PackingSource source =
          spec.packing_path.empty()
              ? run::PackingSource::of(spec.scene)
              : run::PackingSource::packing_file(spec.packing_path, spec.scene.particles.frame);
      sim = run::make_simulation(spec.scene, source, options);
    }
    if (!sim) {
      out.failure = make_failure(FailureKind::internal, "the engine did not build the simulation");
      return out;
    }
    if (sim->setup_failure()) {
      out.failure = *sim->setup_failure();
      return out;
    }
    listener.on_started(spec.id, live);
    run::RunRecorder recorder(spec.scene, rec, nullptr, live.get());
    ForwardingObserver observer(spec, recorder, listener, cancel, skip);
    RunResult result = sim->run(observer, cancel);
    recorder.finish();
    out.cursor = result.cursor;
    diagnostics = result.diagnostics;
    if (observer.limit_failure()) {
      out.kind = RunOutcome::Kind::failed;
      out.failure = observer.limit_failure();
      return out;
    }
    if (observer.nonfinite_step()) {
      out.kind = RunOutcome::Kind::failed;
      Failure f = make_failure(FailureKind::numerical_instability,
                               "an observable record held a non-finite number",
                               "reduce integration.dt_fraction or check the stiffness");
      f.step = observer.nonfinite_step();
      out.failure = f;
      return out;
    }
    switch (result.status) {
      case RunStatus::succeeded:
        out.kind = RunOutcome::Kind::succeeded;
        // The final state, so that particles.from_job can start from this job.
        {
          const analysis::ContactForceState forces = live->contact_force_state();
          io::write_checkpoint(checkpoint, sim->snapshot(), spec.scene_json, &forces);
        }
        break;
      case RunStatus::failed:
        out.kind = RunOutcome::Kind::failed;
        out.failure =
            result.failure.value_or(make_failure(FailureKind::internal, "the run failed"));
        break;
      case RunStatus::cancelled:
        out.kind =
            interrupting.load() ? RunOutcome::Kind::interrupted : RunOutcome::Kind::cancelled;
        break;
    }
  } catch (const std::exception& e) {
    out.kind = RunOutcome::Kind::failed;
    out.failure = disk_full(spec.job_dir, e)
                      ? make_failure(FailureKind::resource_limit,
                                     std::string("the data directory's disk is full: ") + e.what(),
                                     "free space or delete finished jobs, then resubmit")
                      : make_failure(FailureKind::internal, e.what());
    return out;
  }
  if (out.kind == RunOutcome::Kind::succeeded || out.kind == RunOutcome::Kind::cancelled ||
      out.kind == RunOutcome::Kind::failed) {
    try {
      if (live->sheared_strain() > 0) out.summary = analysis::to_json(live->finish());
    } catch (const std::exception& e) {
      listener.on_log(spec.id, std::string("analysis failed: ") + e.what());
    }
    if (!out.summary.is_object()) out.summary = nlohmann::json::object();
    out.summary["diagnostics"] = json::to_json(diagnostics);
    out.summary["warnings"] = json::warnings_json(diagnostics);
    for (const auto& w : diagnostics.warnings)
      listener.on_log(spec.id,
                      "warning (" + w.code + "): " + w.message + "; change " + w.parameter);
  }
  return out;
}

}  // namespace shearcell::server
