// Load generator for the status endpoint: C client threads each send N requests for
// GET /v1/jobs/{id} one after another (closed loop) and check every answer (200, JSON with
// the job's id). Prints p50/p90/p99/max latency and the request rate; asserts nothing.
// A C++ client keeps the generator's own cost small, so on a 2-core machine the figure is
// the daemon's latency, not the load generator's.
//
// Meanwhile a control thread sleeps 0.2 ms in a loop and records how late it wakes: with
// every core busy, that lateness is the scheduler's, and no daemon can answer faster.
//
// With --slow S, S more connections meanwhile send a request's headers one byte a second and
// never finish them (reconnecting when the server closes them), spread over --slow-addresses
// A loopback source addresses (127.0.0.2 ...; default S/8, the daemon's per-address cap):
// the slow-client attack of issue 14. It reports how many of them the server closed or
// refused.
//
// usage: status_latency PORT JOB_ID [--requests N] [--clients C] [--fresh-connections]
//        [--token T] [--slow S] [--slow-addresses A]
#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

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
  int slow = 0;
  int slow_addresses = 0;  // 0: slow / 8, at least 1
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "status_latency: %s\n"
               "usage: status_latency PORT JOB_ID [--requests N] [--clients C] "
               "[--fresh-connections] [--token T] [--slow S] [--slow-addresses A]\n",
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
    else if (a == "--slow")
      o.slow = positive("--slow", value());
    else if (a == "--slow-addresses")
      o.slow_addresses = positive("--slow-addresses", value());
    else
      usage(("unknown option " + a).c_str());
  }
  if (o.slow > 0 && o.slow_addresses == 0) o.slow_addresses = std::max(1, o.slow / 8);
  return o;
}

std::atomic<long> failures{0};  // requests that timed out or answered wrongly

/// One client's latencies in seconds (a failed request counts with its time to fail).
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
      // Under slow-client load a timeout is the figure itself: count it, reconnect, go on.
      if (failures.fetch_add(1) < 5)
        std::fprintf(stderr, "status_latency: request %d failed (%s)\n", i,
                     res ? ("HTTP " + std::to_string(res->status)).c_str()
                         : httplib::to_string(res.error()).c_str());
      client = connect();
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

/// Connections that dribble a request's headers, one byte a second, and never end them.
class SlowClients {
 public:
  SlowClients(const Options& o) : o_(o), socks_(static_cast<std::size_t>(o.slow), -1) {}
  void run(const std::atomic<bool>& stop) {
    static const std::string head =
        "GET /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + std::string(4000, 'a');
    std::vector<std::size_t> sent(socks_.size(), 0);
    for (std::size_t i = 0; i < socks_.size(); ++i) open(i);
    opened_at_start_ = open_count();
    while (!stop.load()) {
      for (std::size_t i = 0; i < socks_.size() && !stop.load(); ++i) {
        if (socks_[i] < 0) {
          open(i);
          sent[i] = 0;
          continue;
        }
        char buf[512];
        const ssize_t got = ::recv(socks_[i], buf, sizeof buf, MSG_DONTWAIT);
        const bool answered =
            got > 0 &&
            std::string(buf, static_cast<std::size_t>(got)).find(" 503 ") != std::string::npos;
        if (got == 0 || answered ||
            ::send(socks_[i], head.data() + sent[i] % head.size(), 1, MSG_NOSIGNAL) != 1) {
          (answered ? refused_ : closed_) += 1;
          ::close(socks_[i]);
          socks_[i] = -1;
          continue;
        }
        ++sent[i];
      }
      for (int k = 0; k < 10 && !stop.load(); ++k)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    for (int& s : socks_)
      if (s >= 0) ::close(s);
  }
  long closed() const { return closed_; }
  long refused() const { return refused_; }
  long opened_at_start() const { return opened_at_start_; }

 private:
  long open_count() const {
    return std::count_if(socks_.begin(), socks_.end(), [](int s) { return s >= 0; });
  }
  void open(std::size_t i) {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0) return;
    sockaddr_in from{};
    from.sin_family = AF_INET;
    from.sin_addr.s_addr = htonl(
        0x7f000002u + static_cast<std::uint32_t>(i % static_cast<std::size_t>(o_.slow_addresses)));
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(o_.port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(s, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
        ::connect(s, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
      ::close(s);
      return;
    }
    socks_[i] = s;
  }
  const Options& o_;
  std::vector<int> socks_;
  long closed_ = 0, refused_ = 0, opened_at_start_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::vector<double> all;
  std::mutex all_mutex;
  std::vector<std::thread> threads;
  std::atomic<bool> stop{false};
  WakeControl control;
  std::thread control_thread([&] { control = measure_wakeups(stop); });
  SlowClients slow(o);
  std::thread slow_thread;
  if (o.slow > 0) {
    slow_thread = std::thread([&] { slow.run(stop); });
    std::this_thread::sleep_for(std::chrono::seconds(2));  // let them take their threads
  }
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
  if (slow_thread.joinable()) slow_thread.join();
  std::sort(all.begin(), all.end());
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(all.size()));
    return 1000.0 * all[std::min(all.size() - 1, i)];
  };
  std::printf(
      "GET /v1/jobs/{id}: %zu requests, %d clients, %s: p50 %.2f ms, p90 %.2f ms, "
      "p99 %.2f ms, max %.2f ms, %.0f req/s, %ld failed\n",
      all.size(), o.clients, o.fresh_connections ? "new connection each" : "keep-alive", at(0.50),
      at(0.90), at(0.99), 1000.0 * all.back(), static_cast<double>(all.size()) / elapsed,
      failures.load());
  std::printf(
      "  control, a thread sleeping 0.2 ms in a loop meanwhile: worst wake-up %.2f ms late, "
      "%ld of %ld wake-ups more than 5 ms late\n",
      control.worst_ms, control.later_than_5ms, control.wakeups);
  if (o.slow > 0)
    std::printf(
        "  slow connections: %d from %d addresses (%ld connected at start); the server closed "
        "%ld and refused %ld (503) meanwhile\n",
        o.slow, o.slow_addresses, slow.opened_at_start(), slow.closed(), slow.refused());
  return 0;
}
