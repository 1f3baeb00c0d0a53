#include "shearcell/server/service.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <httplib.h>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "shearcell/io/library_shutdown.h"
#include "shearcell/server/daemon_log.h"
#include "shearcell/server/guarded_server.h"
#include "shearcell/server/http_api.h"
#include "shearcell/server/job_manager.h"
#include "shearcell/server/job_store.h"
#include "shearcell/server/local_executor.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/slurm_executor.h"
#include "shearcell/server/stream_gate.h"
#include "shearcell/server/sweep_manager.h"

namespace shearcell::server {
namespace {

// Probes the address with the same options the server uses, to report why a bind fails
// (cpp-httplib only says that it failed).
std::string bind_error(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* result = nullptr;
  const std::string service = std::to_string(port);
  if (::getaddrinfo(host.c_str(), service.c_str(), &hints, &result) != 0 || !result)
    return "cannot resolve bind address '" + host + "'";
  std::string message = "cannot bind " + host + ":" + service;
  const int fd = ::socket(result->ai_family, result->ai_socktype, result->ai_protocol);
  if (fd >= 0) {
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    if (::bind(fd, result->ai_addr, result->ai_addrlen) != 0) {
      message += std::string(": ") + std::strerror(errno);
      if (errno == EADDRINUSE)
        message += " (another shearcelld or program listens there; pick --port)";
    }
    ::close(fd);
  }
  ::freeaddrinfo(result);
  return message;
}

}  // namespace

Service::Service(ServerConfig config) : config_(std::move(config)) {}

Service::~Service() {
  stop();
}

bool Service::start(std::string& error) {
  DaemonLog::set_level(config_.log_level);
  io::skip_library_shutdown_at_exit();
  metrics_ = std::make_unique<Metrics>();
  gate_ = std::make_unique<StreamGate>(config_.max_streams);
  store_ = std::make_unique<JobStore>(config_.data_dir);
  jobs_ = std::make_unique<JobManager>(config_, *store_, *metrics_);
  sweeps_ = std::make_unique<SweepManager>(*jobs_, *store_);
  if (config_.executor == "slurm") {
    if (!SlurmExecutor::prepare(config_, error)) return false;
    executor_ = std::make_unique<SlurmExecutor>(config_, *jobs_, *metrics_);
  } else {
    executor_ = std::make_unique<LocalExecutor>(config_.workers, config_.threads_per_job,
                                                config_.worker_nice, config_.max_queue, *jobs_);
  }
  jobs_->set_executor(executor_.get());
  const auto started = std::chrono::steady_clock::now();
  api_ = std::make_unique<HttpApi>(config_, *jobs_, *sweeps_, *metrics_, *gate_, [this, started] {
    MetricGauges g;
    g.jobs_by_state = jobs_->count_by_state();
    g.queue_length = static_cast<std::int64_t>(executor_->queued());
    g.queue_capacity = static_cast<std::int64_t>(executor_->capacity());
    g.workers = executor_->workers();
    g.workers_busy = static_cast<std::int64_t>(executor_->running());
    g.streams_active = gate_->active();
    g.streams_cap = gate_->cap();
    g.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return g;
  });
  ConnectionLimits limits;
  limits.header_timeout_s = config_.header_timeout_s;
  limits.body_timeout_s = config_.body_timeout_s;
  limits.max_connections_per_client = config_.max_connections_per_client;
  auto guarded = std::make_unique<GuardedServer>(limits);
  GuardedServer& server = *guarded;
  http_ = std::move(guarded);
  api_->install(*http_);

  if (config_.port == 0) {
    port_ = server.bind_any_port(config_.bind);
    if (port_ <= 0) {
      error = bind_error(config_.bind, 0);
      return false;
    }
  } else {
    if (!server.bind_port(config_.bind, config_.port)) {
      error = bind_error(config_.bind, config_.port);
      return false;
    }
    port_ = config_.port;
  }

  try {
    DurableFile::make_dir(config_.data_dir);
    // One daemon per data directory: a second one would corrupt the first one's jobs.
    const std::string lock_path = (std::filesystem::path(config_.data_dir) / ".lock").string();
    lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    // A read-only or full file system still lets the existing lock file be locked.
    if (lock_fd_ < 0) lock_fd_ = ::open(lock_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      error = "data directory " + config_.data_dir + " is in use by another shearcelld";
      return false;
    }
    // A store that cannot be written (full disk, read-only mount) is served read-only:
    // the jobs stay listed and downloadable, and nothing on disk is touched.
    if (const std::string why = store_->write_probe(); !why.empty()) {
      jobs_->set_read_only(why);
      DaemonLog::write(LogLevel::error, "read_only_mode", {{"reason", why}});
    } else {
      store_->init();
    }
    // Sweeps first: jobs of a sweep that was never stored were never acknowledged.
    jobs_->recover(sweeps_->recover());
  } catch (const std::exception& e) {
    error = std::string("cannot use the data directory: ") + e.what();
    return false;
  }
  if (!jobs_->read_only()) executor_->start();
  warn_if_open_without_token();
  http_thread_ = std::thread([this] { http_->listen_after_bind(); });
  // Server::stop() is a no-op until the accept loop runs: wait for it, so that an early
  // stop() cannot leave the loop running and its join hanging.
  for (int i = 0; i < 500 && !http_->is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  janitor_ = std::thread([this] {
    std::unique_lock lock(janitor_mutex_);
    while (!stopped_) {
      lock.unlock();
      try {
        jobs_->expire_old_jobs();
      } catch (const std::exception& e) {
        DaemonLog::write(LogLevel::warn, "janitor_failed", {{"what", e.what()}});
      }
      lock.lock();
      janitor_wake_.wait_for(lock, std::chrono::seconds(60), [this] { return stopped_; });
    }
  });
  return true;
}

void Service::warn_if_open_without_token() const {
  if (!config_.token.empty()) return;
  const std::string& b = config_.bind;
  const bool loopback = b == "localhost" || b == "::1" || b.rfind("127.", 0) == 0;
  if (loopback) return;
  DaemonLog::write(LogLevel::warn, "open_without_token",
                   {{"bind", b},
                    {"message", "listening on " + b +
                                    " without --token-file: anyone who can reach this port "
                                    "can submit, cancel and delete jobs"}});
}

void Service::stop() {
  {
    std::lock_guard lock(janitor_mutex_);
    if (stopped_ || !http_) return;
    stopped_ = true;
  }
  janitor_wake_.notify_all();
  const auto t0 = std::chrono::steady_clock::now();
  DaemonLog::write(LogLevel::info, "stopping", {});
  jobs_->set_draining();
  api_->stop_streams();
  if (http_->is_running() || http_thread_.joinable()) http_->stop();
  if (http_thread_.joinable()) http_thread_.join();
  // Running jobs checkpoint and stay "running" on disk: the next start resumes them.
  executor_->shutdown();
  if (janitor_.joinable()) janitor_.join();
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
  DaemonLog::write(
      LogLevel::info, "stopped",
      {{"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}});
}

}  // namespace shearcell::server
