// Many slow clients and bursts of connections against the real daemon (issue 14): clients
// from many loopback addresses that dribble their headers must not hold the HTTP threads,
// a body dribbled byte by byte is cut at the body deadline, and a burst of 200 concurrent
// submissions must be answered, none reset.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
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

// Two clients (every HTTP thread) send complete headers, then their bodies one byte every
// 100 ms, each byte well within the 10 s read timeout: before the body deadline each held
// its thread until the whole declared body came (100 s here). Now both are answered 408
// request-timeout at the 1 s body deadline and closed, and a body that comes in two parts
// within the deadline is still taken.
TEST_F(SlowClients, ABodySentByteByByteIsCutAtTheBodyDeadline) {
  config.http_threads = 2;
  config.body_timeout_s = 1;
  start();
  const std::string headers =
      "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Content-Length: 1000\r\n\r\n";
  std::vector<int> fds;
  for (const char* source : {"127.0.0.2", "127.0.0.3"}) {
    const int fd = connect_from(source, service->port());
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::send(fd, headers.data(), headers.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(headers.size()));
    fds.push_back(fd);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> answers(fds.size());
  std::vector<double> answered_at(fds.size(), -1);
  std::vector<bool> closed(fds.size(), false);
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(6) &&
         std::find(closed.begin(), closed.end(), false) != closed.end()) {
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (closed[i]) continue;
      char buf[2048];
      ssize_t n;
      while ((n = ::recv(fds[i], buf, sizeof buf, MSG_DONTWAIT)) > 0) {
        if (answered_at[i] < 0)
          answered_at[i] =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        answers[i].append(buf, static_cast<std::size_t>(n));
      }
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) closed[i] = true;
      // The body's next byte, also after the answer began (a client that writes its body
      // before it reads): the answer must not be lost to a reset.
      if (!closed[i]) ::send(fds[i], " ", 1, MSG_NOSIGNAL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::size_t i = 0; i < fds.size(); ++i) {
    ::close(fds[i]);
    EXPECT_EQ(answers[i].rfind("HTTP/1.1 408", 0), 0u) << "client " << i << ": " << answers[i];
    EXPECT_NE(answers[i].find("/v1/problems/request-timeout"), std::string::npos) << answers[i];
    EXPECT_GE(answered_at[i], 0.8) << "answered before the deadline";
    EXPECT_LT(answered_at[i], 3.0) << "the body deadline is 1 s";
    EXPECT_TRUE(closed[i]) << "the connection is closed after the 408";
  }
  // A body in two parts, 300 ms apart, within the deadline: the job is created.
  const std::string scene = load_scene().dump();
  const int fd = connect_from("127.0.0.4", service->port());
  ASSERT_GE(fd, 0);
  const std::string head =
      "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nContent-Length: " +
      std::to_string(scene.size()) + "\r\n\r\n" + scene.substr(0, scene.size() / 2);
  ASSERT_EQ(::send(fd, head.data(), head.size(), MSG_NOSIGNAL), static_cast<ssize_t>(head.size()));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string rest = scene.substr(scene.size() / 2);
  EXPECT_EQ(exchange(fd, rest), 201);
  ::close(fd);
  EXPECT_EQ(get_json("/v1/service-info")["limits"]["body_timeout_s"], 1.0);

  // A large body on a slow but steady link: 600 KB at 200 KB/s takes 3 s, three times the
  // body timeout, and keeps its time (1 s more per 64 KiB received).
  std::string padded = scene;
  padded.insert(padded.size() - 1, std::string(600 * 1024 - scene.size(), ' '));
  const int slow = connect_from("127.0.0.5", service->port());
  ASSERT_GE(slow, 0);
  const std::string slow_head =
      "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nContent-Length: " +
      std::to_string(padded.size()) + "\r\n\r\n";
  ASSERT_EQ(::send(slow, slow_head.data(), slow_head.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(slow_head.size()));
  constexpr std::size_t kChunk = 20 * 1024;
  std::size_t sent = 0;
  for (; sent + kChunk < padded.size(); sent += kChunk) {
    ASSERT_EQ(::send(slow, padded.data() + sent, kChunk, MSG_NOSIGNAL),
              static_cast<ssize_t>(kChunk));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::string last = padded.substr(sent);
  EXPECT_EQ(exchange(slow, last), 201);
  ::close(slow);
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
