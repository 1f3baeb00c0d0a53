// The HTTP server with the protections cpp-httplib 0.11.4 lacks against slow and hostile
// clients (its timeouts are per read, so a client sending one byte a second holds a
// pooled thread forever): a deadline for a request's headers, a cap on the connections
// of one client address, and a listen backlog that absorbs bursts (the library's is 5).
// It replaces the library's per-connection loop (the same keep-alive rules) and hands
// each request to the library's own parser and router (Server::process_request).
#pragma once

#include <httplib.h>

#include <map>
#include <mutex>
#include <string>

namespace shearcell::server {

struct ConnectionLimits {
  double header_timeout_s = 5;  ///< from the first byte of a request to its blank line
  int max_connections_per_client = 8;
  int listen_backlog = 1024;
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionLimits limits) : limits_(limits) {}
  /// Binds like bind_to_port / bind_to_any_port and raises the listen backlog.
  bool bind_port(const std::string& host, int port);
  int bind_any_port(const std::string& host);
  /// Connections refused so far because their address held the cap.
  long refused_connections() const;

 private:
  bool process_and_close_socket(socket_t sock) override;
  void raise_backlog();
  bool admit(const std::string& address);
  void release(const std::string& address);

  const ConnectionLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, int> open_by_address_;
  long refused_ = 0;
};

}  // namespace shearcell::server
