#include "shearcell/server/guarded_server.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace shearcell::server {
namespace {

using Clock = std::chrono::steady_clock;

// Set by the stream of the request a pooled thread serves when its body came too late.
thread_local bool t_body_deadline_passed = false;
// How long a connection whose body was cut is read and dropped before it is closed.
constexpr std::chrono::milliseconds kLingerAfterCutBody{1000};

int millis(time_t sec, time_t usec) {
  return static_cast<int>(sec * 1000 + usec / 1000);
}

bool wait_for(socket_t sock, short events, int timeout_ms) {
  pollfd p{sock, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    return r > 0 && (p.revents & (events | POLLHUP | POLLERR)) != 0;
  }
}

std::string numeric_address(const sockaddr_storage& addr, socklen_t len, int* port) {
  char host[NI_MAXHOST] = "", serv[NI_MAXSERV] = "";
  if (::getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, host, sizeof host, serv,
                    sizeof serv, NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return {};
  if (port) *port = std::atoi(serv);
  return host;
}

std::string peer_address(socket_t sock, int* port = nullptr) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getpeername(sock, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return {};
  return numeric_address(addr, len, port);
}

// A socket stream that first hands out the bytes the gate already read (the request's
// headers, and whatever followed them), then reads the socket with the read timeout, and
// nothing after the body deadline: body_timeout_s after the headers, plus 1 s per
// min_body_rate bytes received since.
class BufferedStream : public httplib::Stream {
 public:
  BufferedStream(socket_t sock, std::string buffered, int read_ms, int write_ms,
                 const ConnectionLimits& limits)
      : sock_(sock),
        buffer_(std::move(buffered)),
        read_ms_(read_ms),
        write_ms_(write_ms),
        start_(Clock::now()),
        limits_(limits) {}

  /// What was read from the socket but not consumed (a pipelined next request).
  std::string take_unread() { return buffer_.substr(begin_); }

  bool is_readable() const override { return begin_ < buffer_.size() || wait_readable(); }
  bool is_writable() const override { return wait_for(sock_, POLLOUT, write_ms_); }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == buffer_.size()) {
      if (!wait_readable()) return -1;
      char chunk[4096];
      ssize_t n;
      do {
        n = ::recv(sock_, chunk, sizeof chunk, 0);
      } while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      received_ += static_cast<double>(n);
      buffer_.assign(chunk, static_cast<size_t>(n));
      begin_ = 0;
    }
    const size_t n = std::min(size, buffer_.size() - begin_);
    std::memcpy(ptr, buffer_.data() + begin_, n);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    ssize_t n;
    do {
      n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = peer_address(sock_, &port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
      ip = numeric_address(addr, len, &port);
  }
  socket_t socket() const override { return sock_; }

 private:
  // Waits for bytes up to the read timeout, and never past the read deadline. poll()
  // takes whole milliseconds: it is polled again until the deadline has really passed.
  bool wait_readable() const {
    const auto deadline =
        start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                     limits_.body_timeout_s + received_ / limits_.min_body_rate));
    for (;;) {
      const auto now = Clock::now();
      if (now >= deadline) {
        t_body_deadline_passed = true;
        return false;
      }
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now).count();
      if (wait_for(sock_, POLLIN, static_cast<int>(std::min<long long>(left, read_ms_))))
        return true;
      if (left > read_ms_) return false;  // the read timeout came first
    }
  }

  socket_t sock_;
  std::string buffer_;
  size_t begin_ = 0;
  int read_ms_, write_ms_;
  Clock::time_point start_;
  const ConnectionLimits& limits_;
  double received_ = 0;  ///< bytes read from the socket by this stream
};

bool headers_complete(const std::string& buffer) {
  return buffer.find("\r\n\r\n") != std::string::npos;
}

void send_all(socket_t sock, const std::string& text) {
  ::send(sock, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

std::string problem_response(const char* status_line, const std::string& slug,
                             const std::string& title, int status, const std::string& detail) {
  const std::string body = R"({"type":"/v1/problems/)" + slug + R"(","title":")" + title +
                           R"(","status":)" + std::to_string(status) + R"(,"detail":")" + detail +
                           R"("})";
  return std::string("HTTP/1.1 ") + status_line +
         "\r\nContent-Type: application/problem+json\r\nConnection: close\r\n" +
         (status == 503 ? "Retry-After: 2\r\n" : "") +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

void refuse(socket_t sock, int cap) {
  send_all(sock, problem_response("503 Service Unavailable", "too-many-connections",
                                  "Too many connections from one address", 503,
                                  "this address holds " + std::to_string(cap) +
                                      " connections, the service's limit per client; close "
                                      "some and retry"));
}

/// A lingering close. Closing with unread bytes makes the kernel send a reset, and the
/// answer in flight can be lost in it: end our side, then read and drop what the client
/// sends until it pauses for `idle` or `linger` has passed, then close.
void drain_and_close(socket_t sock, std::chrono::milliseconds linger,
                     std::chrono::milliseconds idle) {
  ::shutdown(sock, SHUT_WR);
  const auto until = Clock::now() + linger;
  char sink[4096];
  while (Clock::now() < until) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now());
    if (!wait_for(sock, POLLIN, static_cast<int>(std::min(left, idle).count()))) break;
    if (::recv(sock, sink, sizeof sink, 0) <= 0) break;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
}

}  // namespace

// A connection between requests, or handed to the pool with a request's headers.
struct GuardedServer::Connection {
  socket_t sock = INVALID_SOCKET;
  std::string address;
  std::string buffer;              ///< bytes read, not yet given to the parser
  size_t requests_left = 0;        ///< keep-alive allowance
  Clock::time_point deadline{};    ///< closed when the gate still holds it by then
  bool receiving_headers = false;  ///< deadline is the header deadline, not idle
};

// The listen loop's thread pool, wrapped so that the gate starts with it and is stopped
// before the pool shuts down (the gate must not hand work to a pool that is gone).
class GuardedServer::GatedPool : public httplib::TaskQueue {
 public:
  GatedPool(GuardedServer& server, httplib::TaskQueue* inner) : server_(server), inner_(inner) {
    server_.start_gate(this);
  }
  void enqueue(std::function<void()> fn) override { inner_->enqueue(std::move(fn)); }
  void shutdown() override {
    server_.stop_gate();
    inner_->shutdown();
  }

 private:
  GuardedServer& server_;
  std::unique_ptr<httplib::TaskQueue> inner_;
};

GuardedServer::GuardedServer(ConnectionLimits limits) : limits_(limits) {}

GuardedServer::~GuardedServer() {
  stop_gate();
}

bool GuardedServer::bind_port(const std::string& host, int port) {
  if (!bind_to_port(host, port)) return false;
  after_bind();
  return true;
}

int GuardedServer::bind_any_port(const std::string& host) {
  const int port = bind_to_any_port(host);
  if (port > 0) after_bind();
  return port;
}

void GuardedServer::after_bind() {
  // listen() again on a listening socket only changes its backlog (Linux, BSD).
  ::listen(svr_sock_, limits_.listen_backlog);
  auto make_pool = new_task_queue;  // the pool HttpApi::install sized
  new_task_queue = [this, make_pool] { return new GatedPool(*this, make_pool()); };
}

bool GuardedServer::body_deadline_passed() {
  return t_body_deadline_passed;
}

long GuardedServer::refused_connections() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

bool GuardedServer::admit(const std::string& address) {
  std::lock_guard lock(mutex_);
  int& open = open_by_address_[address];
  if (open >= limits_.max_connections_per_client) {
    ++refused_;
    if (open == 0) open_by_address_.erase(address);
    return false;
  }
  ++open;
  return true;
}

void GuardedServer::finish(Connection& c, std::chrono::milliseconds linger) {
  {
    std::lock_guard lock(mutex_);
    auto it = open_by_address_.find(c.address);
    if (it != open_by_address_.end() && --it->second <= 0) open_by_address_.erase(it);
  }
  if (linger.count() > 0) {
    // a client still sending its body
    drain_and_close(c.sock, linger, linger);
  } else {
    ::shutdown(c.sock, SHUT_RDWR);
    ::close(c.sock);
  }
  c.sock = INVALID_SOCKET;
}

// Runs on a pooled thread for each accepted socket: admit it and hand it to the gate.
bool GuardedServer::process_and_close_socket(socket_t sock) {
  auto c = std::make_shared<Connection>();
  c->sock = sock;
  c->address = peer_address(sock);
  if (!admit(c->address)) {
    refuse(sock, limits_.max_connections_per_client);
    // The client's first bytes may be unread; it sends no more once refused, so a pause of
    // 20 ms ends the drain (a pooled thread is held 100 ms at most).
    drain_and_close(sock, std::chrono::milliseconds(100), std::chrono::milliseconds(20));
    return false;
  }
  c->requests_left = keep_alive_max_count_;
  park(std::move(c));
  return true;
}

// One request on a pooled thread, its headers already read; then back to the gate.
void GuardedServer::serve(const std::shared_ptr<Connection>& c) {
  t_body_deadline_passed = false;
  BufferedStream stream(c->sock, std::move(c->buffer),
                        millis(read_timeout_sec_, read_timeout_usec_),
                        millis(write_timeout_sec_, write_timeout_usec_), limits_);
  bool closed = false;
  const bool ok = process_request(stream, c->requests_left == 1, closed, nullptr);
  --c->requests_left;
  // A body cut at its deadline leaves the connection out of step with its requests.
  if (t_body_deadline_passed) {
    finish(*c, kLingerAfterCutBody);
    return;
  }
  if (!ok || closed || c->requests_left == 0 || svr_sock_ == INVALID_SOCKET) {
    finish(*c);
    return;
  }
  c->buffer = stream.take_unread();
  park(c);
}

void GuardedServer::park(std::shared_ptr<Connection> c) {
  const auto now = Clock::now();
  c->receiving_headers = !c->buffer.empty();
  c->deadline = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                          c->receiving_headers ? limits_.header_timeout_s
                                               : static_cast<double>(keep_alive_timeout_sec_)));
  std::lock_guard lock(gate_mutex_);
  if (!gate_running_) {
    finish(*c);
    return;
  }
  arriving_.push_back(std::move(c));
  const char wake = 1;
  (void)!::write(wake_[1], &wake, 1);
}

void GuardedServer::start_gate(httplib::TaskQueue* pool) {
  std::lock_guard lock(gate_mutex_);
  if (gate_running_) return;
  if (::pipe2(wake_, O_NONBLOCK | O_CLOEXEC) != 0) wake_[0] = wake_[1] = -1;
  pool_ = pool;
  gate_running_ = true;
  gate_ = std::thread([this] { gate_loop(); });
}

void GuardedServer::stop_gate() {
  {
    std::lock_guard lock(gate_mutex_);
    if (!gate_running_) return;
    gate_running_ = false;
    const char wake = 1;
    (void)!::write(wake_[1], &wake, 1);
  }
  if (gate_.joinable()) gate_.join();
  std::lock_guard lock(gate_mutex_);
  for (auto& c : arriving_) finish(*c);
  arriving_.clear();
  pool_ = nullptr;
  for (int& fd : wake_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
}

// The gate: polls every parked connection, reads what arrives, hands a connection whose
// request headers are complete to the pool, and closes those past their deadline.
void GuardedServer::gate_loop() {
  std::vector<std::shared_ptr<Connection>> parked;
  std::vector<pollfd> fds;
  for (;;) {
    {
      std::lock_guard lock(gate_mutex_);
      if (!gate_running_) break;
      for (auto& c : arriving_) parked.push_back(std::move(c));
      arriving_.clear();
    }
    auto now = Clock::now();
    // A pipelined request may be complete already; otherwise wait for bytes.
    int timeout_ms = 1000;
    fds.assign(1, pollfd{wake_[0], POLLIN, 0});
    for (const auto& c : parked) {
      if (headers_complete(c->buffer)) timeout_ms = 0;
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(c->deadline - now).count();
      timeout_ms = static_cast<int>(std::clamp<long long>(left, 0, timeout_ms));
      fds.push_back(pollfd{c->sock, POLLIN, 0});
    }
    const int r = ::poll(fds.data(), fds.size(), timeout_ms);
    if (r < 0 && errno != EINTR) break;
    if (fds[0].revents & POLLIN) {
      char drain[64];
      while (::read(wake_[0], drain, sizeof drain) > 0) {
      }
    }
    now = Clock::now();
    std::vector<std::shared_ptr<Connection>> ready;
    size_t kept = 0;
    for (size_t i = 0; i < parked.size(); ++i) {
      auto& c = parked[i];
      bool gone = false;
      if (fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR)) {
        char chunk[4096];
        const ssize_t n = ::recv(c->sock, chunk, sizeof chunk, MSG_DONTWAIT);
        if (n > 0) {
          if (!c->receiving_headers) {
            c->receiving_headers = true;
            c->deadline = now + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(limits_.header_timeout_s));
          }
          c->buffer.append(chunk, static_cast<size_t>(n));
        } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
          gone = true;  // the client closed it
        }
      }
      if (!gone && headers_complete(c->buffer)) {
        ready.push_back(std::move(c));
        continue;
      }
      if (!gone && c->buffer.size() > limits_.max_header_bytes) {
        send_all(c->sock,
                 problem_response("431 Request Header Fields Too Large", "headers-too-large",
                                  "Request headers too large", 431,
                                  "a request's headers may hold at most " +
                                      std::to_string(limits_.max_header_bytes) + " bytes"));
        gone = true;
      }
      if (gone || now >= c->deadline) {
        finish(*c);  // past the header deadline, or idle beyond the keep-alive timeout
        continue;
      }
      parked[kept++] = std::move(c);
    }
    parked.resize(kept);
    for (auto& c : ready) pool_->enqueue([this, c] { serve(c); });
  }
  for (auto& c : parked) finish(*c);
}

}  // namespace shearcell::server
