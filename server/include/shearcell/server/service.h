// shearcelld assembled: store, job manager, sweeps, executor, HTTP server, janitor.
// start() binds first (a busy port must not touch the data directory), locks the data
// directory, recovers the store, then serves on a background thread; stop() is the
// SIGTERM path: stop accepting, interrupt running jobs with a checkpoint, return.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "shearcell/server/server_config.h"

namespace httplib {
class Server;
}

namespace shearcell::server {

class JobStore;
class JobManager;
class SweepManager;
class Metrics;
class StreamGate;
class HttpApi;
class Executor;

class Service {
 public:
  explicit Service(ServerConfig config);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// false with a message when the port is busy or the data directory is unusable.
  bool start(std::string& error);
  int port() const { return port_; }
  const ServerConfig& config() const { return config_; }
  void stop();

 private:
  void warn_if_open_without_token() const;
  ServerConfig config_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<StreamGate> gate_;
  std::unique_ptr<JobManager> jobs_;
  std::unique_ptr<SweepManager> sweeps_;
  std::unique_ptr<Executor> executor_;
  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<httplib::Server> http_;
  std::thread http_thread_;
  std::thread janitor_;
  std::mutex janitor_mutex_;
  std::condition_variable janitor_wake_;
  bool stopped_ = false;
  int port_ = 0;
  int lock_fd_ = -1;
};

}  // namespace shearcell::server
