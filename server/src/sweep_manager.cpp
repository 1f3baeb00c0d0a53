#include "shearcell/server/sweep_manager.h"

#include <cmath>
#include <set>

#include "shearcell/analysis/run_analysis.h"
#include "shearcell/server/daemon_log.h"
#include "shearcell/server/id_generator.h"

namespace shearcell::server {
namespace {

constexpr std::size_t kMaxValues = 100;
constexpr std::size_t kMaxSeeds = 32;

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

Problem SweepManager::not_found(const std::string& id) {
  if (!IdGenerator::valid(id, 's'))
    return Problem::make(404, "sweep-not-found",
                         "'" + id.substr(0, 64) + "' is not a sweep id (s + 20 hex digits)");
  return Problem::make(404, "sweep-not-found", "no sweep " + id);
}

void SweepManager::recover() {
  std::lock_guard lock(mutex_);
  for (auto& doc : store_.load_sweeps()) {
    const std::string id = doc.value("id", "");
    if (IdGenerator::valid(id, 's')) sweeps_[id] = std::move(doc);
  }
}

std::size_t SweepManager::count() const {
  std::lock_guard lock(mutex_);
  return sweeps_.size();
}

ApiResult SweepManager::create(const nlohmann::json& body) {
  std::vector<ProblemFieldError> errors;
  if (!body.is_object()) {
    Problem p = Problem::make(422, "invalid-request", "a sweep is a JSON object");
    p.errors.push_back({"", "must be an object {scene, parameter, values, seeds?, fit?}"});
    return ApiResult::fail(p);
  }
  static const std::set<std::string> known{"scene", "parameter", "values", "seeds", "fit", "tags"};
  for (const auto& [k, v] : body.items())
    if (!known.count(k)) errors.push_back({"/" + k, "unknown field"});
  if (!body.contains("scene") || !body["scene"].is_object())
    errors.push_back({"/scene", "required: the base scene (an object)"});
  std::optional<nlohmann::json::json_pointer> pointer;
  if (!body.contains("parameter") || !body["parameter"].is_string()) {
    errors.push_back(
        {"/parameter",
         "required: a JSON Pointer into the scene, e.g. /contact/rotation_threshold/mu_c"});
  } else {
    try {
      pointer.emplace(body["parameter"].get<std::string>());
      if (body["parameter"].get<std::string>().empty())
        errors.push_back({"/parameter", "must point into the scene, not be the scene"});
    } catch (const std::exception&) {
      errors.push_back({"/parameter", "not a valid JSON Pointer (RFC 6901)"});
    }
  }
  if (!body.contains("values") || !body["values"].is_array() || body["values"].empty())
    errors.push_back({"/values", "required: a non-empty array"});
  else if (body["values"].size() > kMaxValues)
    errors.push_back({"/values", "at most " + std::to_string(kMaxValues) + " values"});
  std::vector<std::optional<std::uint64_t>> seeds{std::nullopt};
  if (body.contains("seeds")) {
    const auto& s = body["seeds"];
    if (!s.is_array() || s.empty() || s.size() > kMaxSeeds) {
      errors.push_back({"/seeds", "an array of 1-" + std::to_string(kMaxSeeds) + " seeds"});
    } else {
      seeds.clear();
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (!s[i].is_number_unsigned())
          errors.push_back({"/seeds/" + std::to_string(i), "must be an integer >= 0"});
        else
          seeds.push_back(s[i].get<std::uint64_t>());
      }
    }
  }
  std::string fit = "none";
  if (body.contains("fit")) {
    if (!body["fit"].is_string() ||
        (body["fit"] != "saturating_exponential" && body["fit"] != "none"))
      errors.push_back({"/fit", "one of saturating_exponential, none"});
    else
      fit = body["fit"].get<std::string>();
  }
  if (fit == "saturating_exponential" && body.contains("values") && body["values"].is_array())
    for (std::size_t i = 0; i < body["values"].size(); ++i)
      if (!body["values"][i].is_number())
        errors.push_back({"/values/" + std::to_string(i), "must be a number to be fitted"});
  std::map<std::string, std::string> base_tags;
  // The same rules as a job's tags: they become the tags of every job of the sweep.
  if (body.contains("tags")) JobManager::parse_tags(body["tags"], base_tags, errors);
  if (!errors.empty()) {
    Problem p = Problem::make(422, "invalid-request", "the sweep request is invalid");
    p.errors = std::move(errors);
    return ApiResult::fail(p);
  }
  if (jobs_.draining()) {
    Problem p = Problem::make(503, "shutting-down", "the service is shutting down");
    p.retry_after_s = 5;
    return ApiResult::fail(p);
  }

  // Every job's scene is built and validated before any job exists: all or nothing.
  const auto& values = body["values"];
  std::vector<std::tuple<nlohmann::json, std::optional<std::uint64_t>, PreparedScene>> planned;
  for (std::size_t vi = 0; vi < values.size(); ++vi) {
    for (const auto& seed : seeds) {
      nlohmann::json doc = body["scene"];
      try {
        doc[*pointer] = values[vi];
      } catch (const std::exception& e) {
        Problem p = Problem::make(422, "invalid-request", "the parameter cannot be set");
        p.errors.push_back({"/parameter", std::string("cannot set it in the scene: ") + e.what()});
        return ApiResult::fail(p);
      }
      if (seed) doc["seed"] = *seed;
      PreparedScene prepared;
      if (auto problem = jobs_.prepare(doc, "/scene", prepared)) {
        problem->detail +=
            " (with " + body["parameter"].get<std::string>() + " = " + values[vi].dump() + ")";
        return ApiResult::fail(*problem);
      }
      planned.emplace_back(values[vi], seed, std::move(prepared));
    }
  }
  std::lock_guard create_lock(create_mutex_);
  if (jobs_.free_slots() < planned.size()) {
    Problem p = jobs_.queue_full_problem();
    p.detail = "the sweep needs " + std::to_string(planned.size()) + " queue slots, " +
               std::to_string(jobs_.free_slots()) + " are free";
    return ApiResult::fail(p);
  }
  const std::string id = IdGenerator::next('s');
  nlohmann::json sweep = {{"id", id},
                          {"created_at", rfc3339_now()},
                          {"parameter", body["parameter"]},
                          {"values", values},
                          {"seeds", body.value("seeds", nlohmann::json())},
                          {"fit", fit},
                          {"scene", body["scene"]},
                          {"tags", base_tags},
                          {"cancel_requested", false},
                          {"jobs", nlohmann::json::array()}};
  // The executor may run the sweep's jobs as one unit (a Slurm job array); they are
  // submitted when the batch closes, also when a creation throws.
  struct Batch {
    JobManager& jobs;
    explicit Batch(JobManager& j) : jobs(j) { jobs.begin_batch(); }
    ~Batch() { jobs.end_batch(); }
  };
  std::optional<Batch> batch(std::in_place, jobs_);
  for (auto& [value, seed, prepared] : planned) {
    std::map<std::string, std::string> tags = base_tags;
    tags["sweep"] = id;
    tags["sweep_value"] = value.dump();
    if (seed) tags["sweep_seed"] = std::to_string(*seed);
    const std::uint64_t used_seed = prepared.scene.seed;
    auto job = jobs_.create(std::move(prepared), tags, id, "", "");
    if (!job) break;  // the queue filled meanwhile: the sweep keeps the jobs it got
    sweep["jobs"].push_back({{"value", value}, {"seed", used_seed}, {"job_id", job->id}});
  }
  batch.reset();
  store_.save_sweep(id, sweep);
  {
    std::lock_guard lock(mutex_);
    sweeps_[id] = sweep;
  }
  DaemonLog::write(LogLevel::info, "sweep_created",
                   {{"sweep", id}, {"jobs", sweep["jobs"].size()}});
  ApiResult r = ApiResult::ok(201, view(sweep));
  r.headers["Location"] = "/v1/sweeps/" + id;
  return r;
}

nlohmann::json SweepManager::view(const nlohmann::json& sweep) const {
  nlohmann::json jobs = nlohmann::json::array();
  std::map<std::string, std::int64_t> counts;
  // value (as text, in submission order) -> per-quantity estimates over seeds
  std::vector<std::string> order;
  std::map<std::string, nlohmann::json> value_of;
  std::map<std::string, std::map<std::string, std::vector<nlohmann::json>>> estimates;
  std::map<std::string, std::int64_t> done_of, reached_of;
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
    }
    if (!job || state != "succeeded") continue;
    nlohmann::json summary;
    {
      std::lock_guard lock(job->mutex);
      summary = job->summary;
    }
    ++done_of[key];
    if (!summary.is_object()) continue;
    if (summary.contains("critical_state") && summary["critical_state"].is_object() &&
        summary["critical_state"].value("reached", false))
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
  for (const auto& key : order) {
    nlohmann::json quantities = nlohmann::json::object();
    for (const auto& [name, list] : estimates[key]) quantities[name] = combine(list);
    table.push_back({{"value", value_of[key]},
                     {"runs_succeeded", done_of[key]},
                     {"critical_state_reached", reached_of[key]},
                     {"quantities", quantities}});
    if (quantities.contains("mu_star") && value_of[key].is_number()) {
      fx.push_back(value_of[key].get<double>());
      fy.push_back(quantities["mu_star"]["mean"].get<double>());
      // A zero error bar would give an infinite weight; floor it.
      fs.push_back(std::max(quantities["mu_star"]["error"].get<double>(), 1e-9));
    }
  }
  nlohmann::json fit;
  if (sweep.value("fit", "none") == "saturating_exponential") {
    fit = {{"model", "saturating_exponential"},
           {"formula", "mu_star = A - B exp(-C x)"},
           {"points", fx.size()}};
    if (fx.size() < 3) {
      fit["converged"] = false;
      fit["message"] =
          "needs mu_star for at least 3 values (has " + std::to_string(fx.size()) + ")";
    } else {
      const auto f = analysis::fit_saturating_exponential(fx, fy, fs);
      fit["converged"] = f.converged;
      fit["message"] = f.message;
      fit["parameters"] = {{"A", {{"value", f.a}, {"error", f.a_error}}},
                           {"B", {{"value", f.b}, {"error", f.b_error}}},
                           {"C", {{"value", f.c}, {"error", f.c_error}}}};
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
          {"table", table},
          {"fit", fit}};
}

ApiResult SweepManager::get(const std::string& id) const {
  if (!IdGenerator::valid(id, 's')) return ApiResult::fail(not_found(id));
  nlohmann::json sweep;
  {
    std::lock_guard lock(mutex_);
    auto it = sweeps_.find(id);
    if (it == sweeps_.end()) return ApiResult::fail(not_found(id));
    sweep = it->second;
  }
  return ApiResult::ok(200, view(sweep));
}

ApiResult SweepManager::cancel(const std::string& id) {
  if (!IdGenerator::valid(id, 's')) return ApiResult::fail(not_found(id));
  nlohmann::json sweep;
  {
    std::lock_guard lock(mutex_);
    auto it = sweeps_.find(id);
    if (it == sweeps_.end()) return ApiResult::fail(not_found(id));
    it->second["cancel_requested"] = true;
    sweep = it->second;
  }
  store_.save_sweep(id, sweep);
  bool any = false;
  for (const auto& entry : sweep["jobs"]) {
    auto job = jobs_.find(entry.value("job_id", ""));
    if (!job || is_terminal(job->current_state())) continue;
    if (job->current_state() != JobState::cancelling) any = true;
    jobs_.cancel(job->id);
  }
  return ApiResult::ok(any ? 202 : 200, view(sweep));
}

}  // namespace shearcell::server
