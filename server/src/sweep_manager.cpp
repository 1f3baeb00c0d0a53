#include "shearcell/server/sweep_manager.h"

#include <cmath>
#include <set>

#include "shearcell/analysis/run_analysis.h"
#include "shearcell/server/daemon_log.h"
#include "shearcell/server/id_generator.h"

namespace shearcell::server {
namespace {

// Mean over seeds; the error is the larger of the seeds' spread (3 standard errors, the
// paper's convention) and the per-run errors propagated through the mean.
nlohmann::json combine(const std::vector<nlohmann::json>& estimates) {
  const double n = static_cast<double>(estimates.size());
  double sum = 0, err2 = 0;
  for (const auto& e : estimates) {
    sum += e.value("mean", 0.0);
    const double err = e.value("error", 0.0);
    err2 += err * err;
  }
  const double mean = sum / n;
  double var = 0;
  for (const auto& e : estimates) var += std::pow(e.value("mean", 0.0) - mean, 2);
  const double spread = estimates.size() > 1 ? 3.0 * std::sqrt(var / (n - 1)) / std::sqrt(n) : 0.0;
  const double propagated = std::sqrt(err2) / n;
  return {{"mean", mean},
          {"error", std::max(spread, propagated)},
          {"seed_stddev", estimates.size() > 1 ? std::sqrt(var / (n - 1)) : 0.0},
          {"seeds", estimates.size()}};
}

}  // namespace

ServiceError SweepManager::sweep_not_found(const std::string& id) {
  return ServiceError::not_found(ErrorKind::sweep_not_found, 's', "sweep", id);
}

std::set<std::string> SweepManager::recover() {
  std::lock_guard lock(mutex_);
  std::set<std::string> on_disk;
  for (auto& doc : store_.load_sweeps(&on_disk)) {
    const std::string id = doc.value("id", "");
    if (!IdGenerator::valid(id, 's')) continue;
    const std::string key = doc.value("idempotency_key", "");
    if (!key.empty()) idempotency_[key] = id;
    sweeps_[id] = std::move(doc);
  }
  return on_disk;
}

std::size_t SweepManager::count() const {
  std::lock_guard lock(mutex_);
  return sweeps_.size();
}

std::optional<Result<SweepCreation>> SweepManager::replay(const SweepRequest& request) const {
  if (request.idempotency_key.empty()) return std::nullopt;
  nlohmann::json sweep;
  {
    std::lock_guard lock(mutex_);
    auto it = idempotency_.find(request.idempotency_key);
    if (it == idempotency_.end()) return std::nullopt;
    sweep = sweeps_.at(it->second);
  }
  if (sweep.value("body_hash", "") != request.body_hash) {
    return Result<SweepCreation>(
        ServiceError::make(ErrorKind::idempotency_key_reused,
                           "Idempotency-Key '" + request.idempotency_key + "' was used for sweep " +
                               sweep["id"].get<std::string>() + " with another body"));
  }
  return Result<SweepCreation>(SweepCreation{view(sweep), true});
}

Result<SweepCreation> SweepManager::create(SweepRequest request) {
  // A retry is answered even when no new work is taken (draining, read-only).
  if (auto replayed = replay(request)) return std::move(*replayed);
  if (auto error = jobs_.intake_error_now()) return *error;

  // Every job's scene is built and validated before any job exists: all or nothing.
  const nlohmann::json::json_pointer pointer(request.parameter);
  const auto& values = request.values;
  std::vector<std::tuple<nlohmann::json, std::optional<std::uint64_t>, PreparedScene>> planned;
  for (const auto& value : values) {
    for (const auto& seed : request.seed_list) {
      nlohmann::json doc = request.scene;
      try {
        doc[pointer] = value;
      } catch (const std::exception& e) {
        ServiceError error =
            ServiceError::make(ErrorKind::invalid_request, "the parameter cannot be set");
        error.errors.push_back(
            {"/parameter", std::string("cannot set it in the scene: ") + e.what()});
        return error;
      }
      if (seed) doc["seed"] = *seed;
      PreparedScene prepared;
      if (auto error = jobs_.prepare(doc, "/scene", prepared)) {
        error->detail += " (with " + request.parameter + " = " + value.dump() + ")";
        return *error;
      }
      planned.emplace_back(value, seed, std::move(prepared));
    }
  }
  std::lock_guard create_lock(create_mutex_);
  // Again under the creation lock: the same key sent twice at once makes one sweep.
  if (auto replayed = replay(request)) return std::move(*replayed);
  if (jobs_.free_slots() < planned.size()) {
    ServiceError error = jobs_.queue_full_error();
    error.detail = "the sweep needs " + std::to_string(planned.size()) + " queue slots, " +
                   std::to_string(jobs_.free_slots()) + " are free";
    return error;
  }
  const std::string id = IdGenerator::next('s');
  nlohmann::json sweep = {{"id", id},
                          {"created_at", rfc3339_now()},
                          {"parameter", request.parameter},
                          {"values", values},
                          {"seeds", request.seeds},
                          {"fit", request.fit},
                          {"scene", request.scene},
                          {"tags", request.tags},
                          {"cancel_requested", false},
                          {"jobs", nlohmann::json::array()}};
  if (!request.idempotency_key.empty()) {
    sweep["idempotency_key"] = request.idempotency_key;
    sweep["body_hash"] = request.body_hash;
  }
  // The sweep document is the commit: its jobs are queued only once it is stored, and a
  // restart drops sweep jobs that no stored sweep lists (JobManager::recover).
  std::vector<std::shared_ptr<Job>> created;
  try {
    for (auto& [value, seed, prepared] : planned) {
      std::map<std::string, std::string> tags = request.tags;
      tags["sweep"] = id;
      tags["sweep_value"] = value.dump();
      if (seed) tags["sweep_seed"] = std::to_string(*seed);
      const std::uint64_t used_seed = prepared.scene.seed;
      auto job = jobs_.create(std::move(prepared), tags, id, "", "", false);
      created.push_back(job);
      sweep["jobs"].push_back({{"value", value}, {"seed", used_seed}, {"job_id", job->id}});
    }
    store_.save_sweep(id, sweep);
  } catch (const StoreError& e) {
    for (const auto& job : created) jobs_.discard(job->id);
    return store_error(e.os_error(), e.what());
  }
  // The executor may run the sweep's jobs as one unit (a Slurm job array): they are
  // submitted together when the batch closes.
  jobs_.begin_batch();
  for (const auto& job : created) jobs_.enqueue(job);
  jobs_.end_batch();
  {
    std::lock_guard lock(mutex_);
    sweeps_[id] = sweep;
    if (!request.idempotency_key.empty()) idempotency_[request.idempotency_key] = id;
  }
  DaemonLog::write(LogLevel::info, "sweep_created",
                   {{"sweep", id}, {"jobs", sweep["jobs"].size()}});
  return SweepCreation{view(sweep), false};
}

namespace {

/// Why a job of the sweep gives no critical-state quantities (yet): its state, failure or
/// the detector's verdict. Empty when it does.
std::string missing_reason(const std::string& state, const nlohmann::json& error,
                           const nlohmann::json& summary) {
  if (state == "deleted") return "the job was deleted";
  if (state != "succeeded") {
    std::string r = "the job is " + state;
    if (error.is_object() && error.contains("message") && error["message"].is_string())
      r += ": " + error["message"].get<std::string>();
    return r;
  }
  if (!summary.is_object() || !summary.contains("critical_state") ||
      !summary["critical_state"].is_object())
    return "the job has no analysis (no shear records)";
  const auto& cs = summary["critical_state"];
  if (cs.value("reached", false)) return "";
  return cs.contains("reason") && cs["reason"].is_string() ? cs["reason"].get<std::string>()
                                                           : "no critical state";
}

}  // namespace

nlohmann::json SweepManager::view(const nlohmann::json& sweep) const {
  nlohmann::json jobs = nlohmann::json::array();
  std::map<std::string, std::int64_t> counts;
  // value (as text, in submission order) -> per-quantity estimates over seeds
  std::vector<std::string> order;
  std::map<std::string, nlohmann::json> value_of;
  std::map<std::string, std::map<std::string, std::vector<nlohmann::json>>> estimates;
  std::map<std::string, std::int64_t> done_of, reached_of;
  // Every job that adds nothing to its row, with why: the table never drops a value silently.
  std::map<std::string, nlohmann::json> missing_of;
  for (const auto& entry : sweep["jobs"]) {
    const std::string job_id = entry.value("job_id", "");
    auto job = jobs_.find(job_id);
    const std::string state = job ? to_string(job->current_state()) : "deleted";
    ++counts[state];
    jobs.push_back(
        {{"value", entry["value"]}, {"seed", entry["seed"]}, {"job_id", job_id}, {"state", state}});
    const std::string key = entry["value"].dump();
    if (!value_of.count(key)) {
      order.push_back(key);
      value_of[key] = entry["value"];
      missing_of[key] = nlohmann::json::array();
    }
    nlohmann::json summary, error;
    if (job) {
      std::lock_guard lock(job->mutex);
      summary = job->summary_locked();
      error = job->error;
    }
    if (state == "succeeded") ++done_of[key];
    const std::string why = missing_reason(state, error, summary);
    if (!why.empty()) {
      missing_of[key].push_back(
          {{"job_id", job_id}, {"seed", entry["seed"]}, {"state", state}, {"reason", why}});
      continue;
    }
    ++reached_of[key];
    if (!summary.contains("averages") || !summary["averages"].is_object()) continue;
    for (const auto& [name, est] : summary["averages"].items())
      if (est.is_object() && est.contains("mean") && est["mean"].is_number())
        estimates[key][name].push_back(est);
  }
  const std::size_t total = sweep["jobs"].size();
  std::string state;
  const std::int64_t terminal =
      counts["succeeded"] + counts["failed"] + counts["cancelled"] + counts["deleted"];
  if (static_cast<std::size_t>(terminal) == total) {
    if (counts["succeeded"] == static_cast<std::int64_t>(total))
      state = "succeeded";
    else if (counts["failed"] > 0)
      state = "failed";
    else
      state = "cancelled";
  } else if (sweep.value("cancel_requested", false)) {
    state = "cancelling";
  } else if (counts["running"] + counts["cancelling"] > 0 || terminal > 0) {
    state = "running";
  } else {
    state = "queued";
  }
  nlohmann::json table = nlohmann::json::array();
  std::vector<double> fx, fy, fs;
  bool partial = false;
  for (const auto& key : order) {
    nlohmann::json quantities = nlohmann::json::object();
    for (const auto& [name, list] : estimates[key]) quantities[name] = combine(list);
    const bool complete = missing_of[key].empty();
    partial = partial || !complete;
    nlohmann::json row = {{"value", value_of[key]},
                          {"runs_succeeded", done_of[key]},
                          {"critical_state_reached", reached_of[key]},
                          {"complete", complete},
                          {"quantities", quantities},
                          {"missing", missing_of[key]}};
    if (quantities.empty()) {
      // One line for a table cell: the first job's reason (all are in `missing`).
      row["reason"] = missing_of[key].empty() ? "no quantities"
                                              : missing_of[key][0]["reason"].get<std::string>();
    }
    table.push_back(std::move(row));
    if (quantities.contains("mu_star") && value_of[key].is_number()) {
      fx.push_back(value_of[key].get<double>());
      fy.push_back(quantities["mu_star"]["mean"].get<double>());
      // The table's error bars are 3 standard errors; the fit weighs by 1 / sigma^2. A
      // zero bar would give an infinite weight: floor it.
      fs.push_back(std::max(quantities["mu_star"]["error"].get<double>() / 3.0, 1e-9));
    }
  }
  nlohmann::json fit;
  if (sweep.value("fit", "none") == "saturating_exponential") {
    const auto f = analysis::fit_saturating_exponential(fx, fy, fs);
    fit = {{"model", "saturating_exponential"},
           {"formula", "mu_star = A - B exp(-C x)"},
           {"bounds", "A > 0, 0 <= B <= A, C in c_range"},
           {"points", fx.size()},
           {"converged", f.converged},
           {"message", f.message},
           {"dof", f.dof}};
    if (fx.size() < static_cast<std::size_t>(analysis::kSaturatingFitMinPoints)) {
      fit["message"] = "needs mu_star for at least " +
                       std::to_string(analysis::kSaturatingFitMinPoints) +
                       " values with a critical state (has " + std::to_string(fx.size()) + ")";
    }
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    if (f.c_max > 0) fit["c_range"] = {num(f.c_min), num(f.c_max)};
    // A fit that did not converge has no parameters to draw or quote.
    if (f.converged) {
      fit["parameters"] = {{"A", {{"value", f.a}, {"error", num(f.a_error)}}},
                           {"B", {{"value", f.b}, {"error", num(f.b_error)}}},
                           {"C", {{"value", f.c}, {"error", num(f.c_error)}}}};
      fit["chi2"] = num(f.chi2);
      fit["reduced_chi2"] = num(f.reduced_chi2);
    }
  }
  return {{"id", sweep["id"]},
          {"state", state},
          {"created_at", sweep["created_at"]},
          {"parameter", sweep["parameter"]},
          {"values", sweep["values"]},
          {"seeds", sweep["seeds"]},
          {"fit_model", sweep["fit"]},
          {"counts", counts},
          {"jobs", jobs},
          {"partial", partial},
          {"table", table},
          {"fit", fit}};
}

Result<nlohmann::json> SweepManager::get(const std::string& id) const {
  if (!IdGenerator::valid(id, 's')) return sweep_not_found(id);
  nlohmann::json sweep;
  {
    std::lock_guard lock(mutex_);
    auto it = sweeps_.find(id);
    if (it == sweeps_.end()) return sweep_not_found(id);
    sweep = it->second;
  }
  return view(sweep);
}

Result<SweepCancellation> SweepManager::cancel(const std::string& id) {
  if (!IdGenerator::valid(id, 's')) return sweep_not_found(id);
  nlohmann::json sweep;
  {
    std::lock_guard lock(mutex_);
    auto it = sweeps_.find(id);
    if (it == sweeps_.end()) return sweep_not_found(id);
    sweep = it->second;
  }
  sweep["cancel_requested"] = true;
  try {
    store_.save_sweep(id, sweep);
  } catch (const StoreError& e) {
    // Nothing cancelled and the sweep as it was: the client may retry (507/503, not 500).
    return store_error(e.os_error(), e.what());
  }
  {
    std::lock_guard lock(mutex_);
    sweeps_[id]["cancel_requested"] = true;
  }
  bool any = false;
  for (const auto& entry : sweep["jobs"]) {
    auto job = jobs_.find(entry.value("job_id", ""));
    if (!job || is_terminal(job->current_state())) continue;
    if (job->current_state() != JobState::cancelling) any = true;
    // A job that finished meanwhile refuses the cancel (job_finished): nothing to do.
    (void)jobs_.cancel(job->id);
  }
  return SweepCancellation{view(sweep), any};
}

}  // namespace shearcell::server
