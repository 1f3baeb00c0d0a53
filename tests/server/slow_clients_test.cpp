// Many slow clients and bursts of connections against the real daemon (issue 14): clients
// from many loopback addresses that dribble their headers must not hold the HTTP threads,
// and a burst of 200 concurrent submissions must be answered, none reset.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <barrier>

#include "loopback_client.h"
#include "service_fixture.h"

namespace shearcell::server::test {
namespace {

/// Sends `request` whole and returns the answer's status code, or -errno when the
/// connection failed or was reset before an answer came.
int exchange(int fd, const std::string& request) {
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) !=
      static_cast<ssize_t>(request.size()))
    return -errno;
  std::string answer;
  char buf[1024];
  while (answer.find("\r\n") == std::string::npos) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 60000) != 1) return -ETIMEDOUT;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return n == 0 ? -ECONNRESET : -errno;
    answer.append(buf, static_cast<std::size_t>(n));
  }
  return std::atoi(answer.c_str() + answer.find(' ') + 1);
}

class SlowClients : public ServiceFixture {};

// Before the header gate (GuardedServer), a connection waiting for its headers held a
// pooled thread until the header deadline: 64 slow clients from 16 addresses (each within
// the per-address cap) kept 8 threads busy for 8 rounds of 5 s, and a status request
// waited behind them (it timed out at 30 s).
TEST_F(SlowClients, SixtyFourSlowClientsFromSixteenAddressesDoNotDelayStatus) {
  config.http_threads = 8;
  config.max_streams = 2;
  config.header_timeout_s = 5;
  config.max_connections_per_client = 4;
  start();
  const std::string id = submit(load_scene());
  std::vector<int> slow;
  for (int i = 0; i < 64; ++i) {
    const int fd = connect_from("127.0.0." + std::to_string(2 + i / 4), service->port());
    ASSERT_GE(fd, 0);
    ::send(fd, "GET /v1/jobs HTTP/1.1\r\nHo", 25, MSG_NOSIGNAL);
    slow.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = client()->Get(("/v1/jobs/" + id).c_str());
    worst = std::max(worst,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_TRUE(r) << "request " << i << ": " << httplib::to_string(r.error());
    EXPECT_EQ(r->status, 200);
  }
  // The header deadline is 5 s: a request that waited for a slow client's thread takes
  // that long; one served at once takes milliseconds (2 s leaves room for a busy machine).
  EXPECT_LT(worst, 2.0) << "a status request waited behind slow clients";
  // The slow connections are still open (not yet at their deadline), held by no thread.
  int open = 0;
  for (int fd : slow) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) == 0) ++open;
  }
  EXPECT_EQ(open, 64);
  // And they are closed at their deadline.
  std::this_thread::sleep_for(std::chrono::milliseconds(5500));
  const int closed = close_and_count_closed_by_server(slow);
  EXPECT_EQ(closed, 64);
}

// 200 clients (25 addresses x 8, the per-address cap) connect at the same moment and each
// submits a job: every one gets 201, none is refused or reset (the library's listen
// backlog of 5 reset some at 20 x 10).
TEST_F(SlowClients, BurstOfTwoHundredConcurrentSubmissionsIsAnsweredWithoutResets) {
  config.max_queue = 256;
  config.max_connections_per_client = 8;
  start();
  const std::string scene = load_scene().dump();
  const std::string request =
      "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nConnection: close\r\n"
      "Content-Length: " +
      std::to_string(scene.size()) + "\r\n\r\n" + scene;
  constexpr int kClients = 200;
  std::vector<int> status(kClients, 0);
  std::barrier start_line(kClients);
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i)
    clients.emplace_back([&, i] {
      start_line.arrive_and_wait();
      const int fd = connect_from("127.0.1." + std::to_string(1 + i % 25), service->port());
      status[static_cast<std::size_t>(i)] = fd < 0 ? -errno : exchange(fd, request);
      if (fd >= 0) ::close(fd);
    });
  for (auto& t : clients) t.join();
  std::map<int, int> by_status;
  for (int s : status) ++by_status[s];
  EXPECT_EQ(by_status[201], kClients) << [&] {
    std::string text;
    for (auto [s, n] : by_status) text += std::to_string(s) + ": " + std::to_string(n) + "; ";
    return text;
  }();
  EXPECT_EQ(get_json("/v1/jobs?limit=200")["jobs"].size(), static_cast<std::size_t>(kClients));
}

}  // namespace
}  // namespace shearcell::server::test
