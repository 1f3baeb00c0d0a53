#include "shearcell/server/metrics.h"

#include <sstream>

namespace shearcell::server {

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
  o << "# HELP shearcell_jobs_submitted_total Jobs accepted with 201.\n"
       "# TYPE shearcell_jobs_submitted_total counter\n"
    << "shearcell_jobs_submitted_total " << jobs_submitted_.load() << "\n";
  o << "# HELP shearcell_jobs_finished_total Jobs that reached a terminal state.\n"
       "# TYPE shearcell_jobs_finished_total counter\n";
  for (const char* s : {"succeeded", "failed", "cancelled"}) {
    auto it = finished_.find(s);
    o << "shearcell_jobs_finished_total{state=\"" << s << "\"} "
      << (it == finished_.end() ? 0 : it->second) << "\n";
  }
  o << "# HELP shearcell_jobs_resumed_total Jobs continued after a daemon restart.\n"
       "# TYPE shearcell_jobs_resumed_total counter\n"
    << "shearcell_jobs_resumed_total " << jobs_resumed_.load() << "\n";
  o << "# HELP shearcell_jobs Jobs in the store, by state.\n# TYPE shearcell_jobs gauge\n";
  for (const auto& [state, n] : g.jobs_by_state)
    o << "shearcell_jobs{state=\"" << state << "\"} " << n << "\n";
  o << "# HELP shearcell_queue_length Jobs waiting for a worker.\n# TYPE shearcell_queue_length "
       "gauge\n"
    << "shearcell_queue_length " << g.queue_length << "\n"
    << "# HELP shearcell_queue_capacity --max-queue.\n# TYPE shearcell_queue_capacity gauge\n"
    << "shearcell_queue_capacity " << g.queue_capacity << "\n"
    << "# HELP shearcell_workers Worker threads.\n# TYPE shearcell_workers gauge\n"
    << "shearcell_workers " << g.workers << "\n"
    << "# HELP shearcell_workers_busy Workers running a job.\n# TYPE shearcell_workers_busy gauge\n"
    << "shearcell_workers_busy " << g.workers_busy << "\n"
    << "# HELP shearcell_streams_active Open event streams and long-polls.\n"
       "# TYPE shearcell_streams_active gauge\n"
    << "shearcell_streams_active " << g.streams_active << "\n"
    << "# HELP shearcell_streams_cap --max-streams.\n# TYPE shearcell_streams_cap gauge\n"
    << "shearcell_streams_cap " << g.streams_cap << "\n"
    << "# HELP shearcell_streams_rejected_total Streams answered 503 at the cap.\n"
       "# TYPE shearcell_streams_rejected_total counter\n"
    << "shearcell_streams_rejected_total " << streams_rejected_.load() << "\n"
    << "# HELP shearcell_observable_records_total Observable records logged.\n"
       "# TYPE shearcell_observable_records_total counter\n"
    << "shearcell_observable_records_total " << observables_.load() << "\n"
    << "# HELP shearcell_events_total Events appended to job logs.\n"
       "# TYPE shearcell_events_total counter\n"
    << "shearcell_events_total " << events_.load() << "\n"
    << "# HELP shearcell_simulation_steps_total Time steps run by all jobs.\n"
       "# TYPE shearcell_simulation_steps_total counter\n"
    << "shearcell_simulation_steps_total " << steps_.load() << "\n"
    << "# HELP shearcell_uptime_seconds Seconds since the daemon started.\n"
       "# TYPE shearcell_uptime_seconds gauge\n"
    << "shearcell_uptime_seconds " << g.uptime_s << "\n";
  return o.str();
}

}  // namespace shearcell::server
