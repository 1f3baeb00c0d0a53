#include "shearcell/server/guarded_server.h"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace shearcell::server {
namespace {

using Clock = std::chrono::steady_clock;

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

// A socket stream whose reads give up when a request's headers have not all arrived by
// the deadline (begin_request() starts it), whatever the pace of the bytes.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(socket_t sock, int read_ms, int write_ms, double header_timeout_s)
      : sock_(sock), read_ms_(read_ms), write_ms_(write_ms), header_timeout_s_(header_timeout_s) {}

  void begin_request() {
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(header_timeout_s_));
    in_headers_ = true;
    matched_ = 0;
  }
  bool timed_out() const { return timed_out_; }
  bool has_buffered() const { return begin_ < end_; }

  bool is_readable() const override { return begin_ < end_ || wait_for(sock_, POLLIN, timeout()); }
  bool is_writable() const override { return wait_for(sock_, POLLOUT, write_ms_); }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == end_) {
      if (!wait_for(sock_, POLLIN, timeout())) {
        timed_out_ = in_headers_ && Clock::now() >= deadline_;
        return -1;
      }
      ssize_t n;
      do {
        n = ::recv(sock_, buffer_, sizeof buffer_, 0);
      } while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      begin_ = 0;
      end_ = static_cast<size_t>(n);
    }
    const size_t n = std::min(size, end_ - begin_);
    std::memcpy(ptr, buffer_ + begin_, n);
    begin_ += n;
    if (in_headers_) track_headers(ptr, n);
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
  // Reads wait at most the read timeout, and while headers arrive no later than the deadline.
  int timeout() const {
    if (!in_headers_) return read_ms_;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - Clock::now()).count();
    return static_cast<int>(std::max<long long>(0, std::min<long long>(left, read_ms_)));
  }
  void track_headers(const char* p, size_t n) {
    static const char kEnd[] = "\r\n\r\n";
    for (size_t i = 0; i < n && in_headers_; ++i) {
      if (p[i] == kEnd[matched_])
        ++matched_;
      else
        matched_ = p[i] == '\r' ? 1 : 0;
      if (matched_ == 4) in_headers_ = false;
    }
  }

  socket_t sock_;
  int read_ms_, write_ms_;
  double header_timeout_s_;
  Clock::time_point deadline_{};
  bool in_headers_ = false, timed_out_ = false;
  int matched_ = 0;
  char buffer_[4096];
  size_t begin_ = 0, end_ = 0;
};

void refuse(socket_t sock, int cap) {
  const std::string body =
      R"({"type":"/v1/problems/too-many-connections","title":"Too many connections from one address","status":503,"detail":"this address holds )" +
      std::to_string(cap) +
      R"( connections, the service's limit per client; close some and retry"})";
  const std::string head =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/problem+json\r\n"
      "Retry-After: 2\r\nConnection: close\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n";
  const std::string all = head + body;
  ::send(sock, all.data(), all.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

}  // namespace

bool GuardedServer::bind_port(const std::string& host, int port) {
  if (!bind_to_port(host, port)) return false;
  raise_backlog();
  return true;
}

int GuardedServer::bind_any_port(const std::string& host) {
  const int port = bind_to_any_port(host);
  if (port > 0) raise_backlog();
  return port;
}

void GuardedServer::raise_backlog() {
  // listen() again on a listening socket only changes its backlog (Linux, BSD).
  ::listen(svr_sock_, limits_.listen_backlog);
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

void GuardedServer::release(const std::string& address) {
  std::lock_guard lock(mutex_);
  auto it = open_by_address_.find(address);
  if (it != open_by_address_.end() && --it->second <= 0) open_by_address_.erase(it);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  const std::string address = peer_address(sock);
  bool ok = false;
  if (!admit(address)) {
    refuse(sock, limits_.max_connections_per_client);
  } else {
    DeadlineStream stream(sock, millis(read_timeout_sec_, read_timeout_usec_),
                          millis(write_timeout_sec_, write_timeout_usec_),
                          limits_.header_timeout_s);
    // The library's keep-alive loop: at most keep_alive_max_count_ requests, each within
    // keep_alive_timeout_sec_ of the previous one, until the server stops.
    for (size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
      if (!stream.has_buffered() &&
          !wait_for(sock, POLLIN, static_cast<int>(keep_alive_timeout_sec_ * 1000)))
        break;
      stream.begin_request();
      bool closed = false;
      ok = process_request(stream, left == 1, closed, nullptr);
      if (!ok || closed) break;
    }
    release(address);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace shearcell::server
