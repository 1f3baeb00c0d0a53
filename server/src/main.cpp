// shearcelld: the HTTP job service (service.md). Signals are taken by sigwait on the main
// thread, so no handler runs in async-signal context and every other thread keeps them
// blocked.
#include <pthread.h>
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "shearcell/server/daemon_log.h"
#include "shearcell/server/service.h"
#include "shearcell/version.h"

namespace {

int run_daemon(int argc, char** argv) {
  using namespace shearcell::server;
  std::vector<std::string> args(argv + 1, argv + argc);
  ParsedCommandLine parsed = parse_command_line(args, std::thread::hardware_concurrency());
  if (parsed.help) {
    std::fputs(parsed.message.c_str(), stdout);
    return 0;
  }
  if (!parsed.config) {
    DaemonLog::write(LogLevel::error, "bad_command_line", {{"message", parsed.message}});
    return 2;
  }
  std::signal(SIGPIPE, SIG_IGN);
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  Service service(*parsed.config);
  std::string error;
  if (!service.start(error)) {
    DaemonLog::write(LogLevel::error, "start_failed", {{"message", error}});
    return 1;
  }
  const ServerConfig& c = service.config();
  // Always printed, whatever --log-level: scripts read the actual port from this line.
  const nlohmann::json line = {
      {"time", rfc3339_now()},        {"level", "info"},
      {"event", "listening"},         {"bind", c.bind},
      {"port", service.port()},       {"data_dir", c.data_dir},
      {"workers", c.workers},         {"threads_per_job", c.threads_per_job},
      {"worker_nice", c.worker_nice}, {"version", shearcell::version_string()}};
  std::fprintf(stderr, "%s\n", line.dump().c_str());
  std::fflush(stderr);
  int sig = 0;
  sigwait(&signals, &sig);
  DaemonLog::write(LogLevel::info, "signal", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
  service.stop();
  return 0;
}

}  // namespace

// An exception that escaped would end the daemon in std::terminate with no word of why.
int main(int argc, char** argv) {
  try {
    return run_daemon(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shearcelld: fatal: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "shearcelld: fatal: unknown exception\n");
  }
  return 1;
}
