// Load generator for the status endpoint: C client threads each send N requests for
// GET /v1/jobs/{id} one after another (closed loop) and check every answer (200, JSON with
// the job's id). Prints p50/p90/p99/max latency and the request rate; asserts nothing.
// A C++ client keeps the generator's own cost small, so on a 2-core machine the figure is
// the daemon's latency, not the load generator's.
//
// Meanwhile a control thread sleeps 0.2 ms in a loop and records how late it wakes: with
// every core busy, that lateness is the scheduler's, and no daemon can answer faster.
//
// usage: status_latency PORT JOB_ID [--requests N] [--clients C] [--fresh-connections]
//        [--token T]
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Options {
  int port = 0;
  std::string job;
  int requests = 1000;
  int clients = 2;
  bool fresh_connections = false;  // a new TCP connection per request, as curl in a loop
  std::string token;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "status_latency: %s\n"
               "usage: status_latency PORT JOB_ID [--requests N] [--clients C] "
               "[--fresh-connections] [--token T]\n",
               why);
  std::exit(2);
}

int positive(const char* flag, const char* text) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v <= 0 || v > 1000000)
    usage((std::string(flag) + " needs a positive integer, got '" + text + "'").c_str());
  return static_cast<int>(v);
}

Options parse(int argc, char** argv) {
  if (argc < 3) usage("PORT and JOB_ID are required");
  Options o;
  o.port = positive("PORT", argv[1]);
  o.job = argv[2];
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage((a + " needs a value").c_str());
      return argv[++i];
    };
    if (a == "--requests")
      o.requests = positive("--requests", value());
    else if (a == "--clients")
      o.clients = positive("--clients", value());
    else if (a == "--fresh-connections")
      o.fresh_connections = true;
    else if (a == "--token")
      o.token = value();
    else
      usage(("unknown option " + a).c_str());
  }
  return o;
}

/// One client's latencies in seconds; exits on the first wrong answer.
std::vector<double> run_client(const Options& o) {
  std::vector<double> latencies;
  latencies.reserve(static_cast<std::size_t>(o.requests));
  const std::string path = "/v1/jobs/" + o.job;
  httplib::Headers headers;
  if (!o.token.empty()) headers.emplace("Authorization", "Bearer " + o.token);
  auto connect = [&] {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", o.port);
    c->set_keep_alive(!o.fresh_connections);
    c->set_read_timeout(10, 0);
    return c;
  };
  auto client = connect();
  for (int i = 0; i < o.requests; ++i) {
    if (o.fresh_connections) client = connect();
    const auto t0 = std::chrono::steady_clock::now();
    auto res = client->Get(path, headers);
    bool ok = res && res->status == 200;
    if (ok) {
      const auto doc = nlohmann::json::parse(res->body, nullptr, false);
      ok = doc.is_object() && doc.value("id", "") == o.job;
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (!ok) {
      std::fprintf(stderr, "status_latency: request %d failed (%s)\n", i,
                   res ? ("HTTP " + std::to_string(res->status)).c_str()
                       : httplib::to_string(res.error()).c_str());
      std::exit(1);
    }
    latencies.push_back(std::chrono::duration<double>(t1 - t0).count());
  }
  return latencies;
}

/// Worst and count of late wake-ups of a thread that sleeps 0.2 ms at a time until `stop`.
struct WakeControl {
  double worst_ms = 0;
  long wakeups = 0;
  long later_than_5ms = 0;
};

WakeControl measure_wakeups(const std::atomic<bool>& stop) {
  WakeControl w;
  const auto nap = std::chrono::microseconds(200);
  while (!stop.load()) {
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(nap);
    const double late_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0 - nap)
            .count();
    ++w.wakeups;
    w.worst_ms = std::max(w.worst_ms, late_ms);
    if (late_ms > 5) ++w.later_than_5ms;
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::vector<double> all;
  std::mutex all_mutex;
  std::vector<std::thread> threads;
  std::atomic<bool> stop{false};
  WakeControl control;
  std::thread control_thread([&] { control = measure_wakeups(stop); });
  const auto start = std::chrono::steady_clock::now();
  for (int c = 0; c < o.clients; ++c)
    threads.emplace_back([&] {
      auto mine = run_client(o);
      std::lock_guard lock(all_mutex);
      all.insert(all.end(), mine.begin(), mine.end());
    });
  for (auto& t : threads) t.join();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stop.store(true);
  control_thread.join();
  std::sort(all.begin(), all.end());
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(all.size()));
    return 1000.0 * all[std::min(all.size() - 1, i)];
  };
  std::printf(
      "GET /v1/jobs/{id}: %zu requests, %d clients, %s: p50 %.2f ms, p90 %.2f ms, "
      "p99 %.2f ms, max %.2f ms, %.0f req/s\n",
      all.size(), o.clients, o.fresh_connections ? "new connection each" : "keep-alive", at(0.50),
      at(0.90), at(0.99), 1000.0 * all.back(), static_cast<double>(all.size()) / elapsed);
  std::printf(
      "  control, a thread sleeping 0.2 ms in a loop meanwhile: worst wake-up %.2f ms late, "
      "%ld of %ld wake-ups more than 5 ms late\n",
      control.worst_ms, control.later_than_5ms, control.wakeups);
  return 0;
}
