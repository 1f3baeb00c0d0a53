// Fuzz target: the HTTP request path up to and through the handlers. The bytes are what a
// client sends on one connection; cpp-httplib's own parser reads each request from them
// (request line, headers, query, body) and its router hands it to the service's handlers
// (HttpApi::install), which run against a real job store in a temporary directory. The
// executor is never started: accepted jobs stay queued, so nothing simulates, and the
// queue cap bounds what the store holds. Streams and long polls end at once
// (stop_streams), so a request cannot hang the fuzzer.
#include <httplib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "fuzz_targets.h"
#include "shearcell/server/daemon_log.h"
#include "shearcell/server/http_api.h"
#include "shearcell/server/job_manager.h"
#include "shearcell/server/job_store.h"
#include "shearcell/server/local_executor.h"
#include "shearcell/server/metrics.h"
#include "shearcell/server/stream_gate.h"
#include "shearcell/server/sweep_manager.h"

namespace shearcell::fuzz {
namespace {

using namespace shearcell::server;

// The token the seed requests carry, so that mutations reach past authentication.
constexpr const char* kToken = "fuzz-token";

// One connection's bytes; what the server writes back is dropped.
class MemoryStream : public httplib::Stream {
 public:
  MemoryStream(const char* data, std::size_t size) : data_(data), size_(size) {}
  bool is_readable() const override { return pos_ < size_; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const std::size_t n = std::min(size, size_ - pos_);
    std::memcpy(ptr, data_ + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char*, size_t size) override { return static_cast<ssize_t>(size); }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return INVALID_SOCKET; }
  bool exhausted() const { return pos_ >= size_; }

 private:
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// The library's request processing is protected: this exposes it for in-memory streams.
class InMemoryServer : public httplib::Server {
 public:
  bool process(httplib::Stream& stream, bool last, bool& closed) {
    return process_request(stream, last, closed, nullptr);
  }
};

struct FuzzedService {
  ServerConfig config;
  std::unique_ptr<JobStore> store;
  Metrics metrics;
  StreamGate gate{2};
  std::unique_ptr<JobManager> jobs;
  std::unique_ptr<SweepManager> sweeps;
  std::unique_ptr<LocalExecutor> executor;
  std::unique_ptr<HttpApi> api;
  InMemoryServer server;

  FuzzedService() {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("shearcell-fuzz-http-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    config.data_dir = dir.string();
    // The service lives until the process exits; its store goes with it.
    static std::string store_dir = dir.string();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(store_dir, ec);
    });
    config.token = kToken;
    config.max_queue = 8;
    config.max_streams = 2;
    config.log_level = "error";
    DaemonLog::set_level(config.log_level);
    store = std::make_unique<JobStore>(config.data_dir);
    jobs = std::make_unique<JobManager>(config, *store, metrics);
    sweeps = std::make_unique<SweepManager>(*jobs, *store);
    executor = std::make_unique<LocalExecutor>(1, 1, 0, config.max_queue, *jobs);
    jobs->set_executor(executor.get());
    api = std::make_unique<HttpApi>(config, *jobs, *sweeps, metrics, gate,
                                    [] { return MetricGauges{}; });
    api->install(server);
    api->stop_streams();
    store->init();
    jobs->recover(sweeps->recover());
  }
};

}  // namespace

int http_request_input(const std::uint8_t* data, std::size_t size) {
  static FuzzedService* service = new FuzzedService();  // lives for the whole run
  MemoryStream stream(reinterpret_cast<const char*>(data), size);
  // The keep-alive loop of GuardedServer: requests one after another until the bytes end.
  for (int left = 8; left > 0 && !stream.exhausted(); --left) {
    bool closed = false;
    if (!service->server.process(stream, left == 1, closed) || closed) break;
  }
  return 0;
}

}  // namespace shearcell::fuzz

SHEARCELL_FUZZ_TARGET(shearcell::fuzz::http_request_input)
