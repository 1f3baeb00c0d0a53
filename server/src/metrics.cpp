#include "shearcell/server/metrics.h"

#include <sstream>

namespace shearcell::server {
namespace {

// One metric without labels: its HELP and TYPE lines and its sample.
template <class T>
void scalar(std::ostream& o, const char* name, const char* type, const char* help, T value) {
  o << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
    << name << ' ' << value << '\n';
}

}  // namespace

void Metrics::observe_request(const std::string& method, int status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{method, status}];
  for (std::size_t i = 0; i < kBuckets.size(); ++i)
    if (seconds <= kBuckets[i]) ++bucket_counts_[i];
  ++duration_count_;
  duration_sum_ += seconds;
}

void Metrics::count_finished(const std::string& state) {
  std::lock_guard lock(mutex_);
  ++finished_[state];
}

void Metrics::count_slurm_failure(const std::string& kind) {
  std::lock_guard lock(mutex_);
  ++slurm_failures_[kind];
}

std::string Metrics::render(const MetricGauges& g) const {
  std::ostringstream o;
  std::lock_guard lock(mutex_);
  o << "# HELP shearcell_http_requests_total HTTP requests answered, by method and status.\n"
       "# TYPE shearcell_http_requests_total counter\n";
  for (const auto& [key, n] : requests_)
    o << "shearcell_http_requests_total{method=\"" << key.first << "\",code=\"" << key.second
      << "\"} " << n << "\n";
  o << "# HELP shearcell_http_request_duration_seconds Time to produce a response (streams: "
       "until headers).\n# TYPE shearcell_http_request_duration_seconds histogram\n";
  for (std::size_t i = 0; i < kBuckets.size(); ++i)
    o << "shearcell_http_request_duration_seconds_bucket{le=\"" << kBuckets[i] << "\"} "
      << bucket_counts_[i] << "\n";
  o << "shearcell_http_request_duration_seconds_bucket{le=\"+Inf\"} " << duration_count_ << "\n"
    << "shearcell_http_request_duration_seconds_sum " << duration_sum_ << "\n"
    << "shearcell_http_request_duration_seconds_count " << duration_count_ << "\n";
  scalar(o, "shearcell_jobs_submitted_total", "counter", "Jobs accepted with 201.",
         jobs_submitted_.load());
  o << "# HELP shearcell_jobs_finished_total Jobs that reached a terminal state.\n"
       "# TYPE shearcell_jobs_finished_total counter\n";
  for (const char* s : {"succeeded", "failed", "cancelled"}) {
    auto it = finished_.find(s);
    o << "shearcell_jobs_finished_total{state=\"" << s << "\"} "
      << (it == finished_.end() ? 0 : it->second) << "\n";
  }
  scalar(o, "shearcell_jobs_resumed_total", "counter", "Jobs continued after a daemon restart.",
         jobs_resumed_.load());
  o << "# HELP shearcell_jobs Jobs in the store, by state.\n# TYPE shearcell_jobs gauge\n";
  for (const auto& [state, n] : g.jobs_by_state)
    o << "shearcell_jobs{state=\"" << state << "\"} " << n << "\n";
  scalar(o, "shearcell_queue_length", "gauge", "Jobs waiting for a worker.", g.queue_length);
  scalar(o, "shearcell_queue_capacity", "gauge", "--max-queue.", g.queue_capacity);
  scalar(o, "shearcell_workers", "gauge", "Worker threads.", g.workers);
  scalar(o, "shearcell_workers_busy", "gauge", "Workers running a job.", g.workers_busy);
  scalar(o, "shearcell_streams_active", "gauge", "Open event streams and long-polls.",
         g.streams_active);
  scalar(o, "shearcell_streams_cap", "gauge", "--max-streams.", g.streams_cap);
  scalar(o, "shearcell_streams_rejected_total", "counter", "Streams answered 503 at the cap.",
         streams_rejected_.load());
  scalar(o, "shearcell_observable_records_total", "counter", "Observable records logged.",
         observables_.load());
  scalar(o, "shearcell_events_total", "counter", "Events appended to job logs.", events_.load());
  scalar(o, "shearcell_simulation_steps_total", "counter", "Time steps run by all jobs.",
         steps_.load());
  scalar(o, "shearcell_slurm_submissions_total", "counter",
         "sbatch submissions accepted by Slurm (a sweep's job array counts once).",
         slurm_submissions_.load());
  o << "# HELP shearcell_slurm_failures_total Slurm submissions refused (kind=submit) and jobs "
       "Slurm ended as failed, by kind.\n# TYPE shearcell_slurm_failures_total counter\n";
  for (const auto& [kind, n] : slurm_failures_)
    o << "shearcell_slurm_failures_total{kind=\"" << kind << "\"} " << n << "\n";
  scalar(o, "shearcell_uptime_seconds", "gauge", "Seconds since the daemon started.", g.uptime_s);
  return o.str();
}

}  // namespace shearcell::server
