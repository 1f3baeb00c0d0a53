// The HTTP server with the protections cpp-httplib 0.11.4 lacks against slow and hostile
// clients (its timeouts are per read, and each connection holds a pooled thread while it
// waits, so a client sending one byte a second holds a thread forever, and as many such
// clients as threads take the API down):
//  - a header gate: one thread polls every connection that is between requests (new,
//    idle keep-alive, or sending its headers) and gathers each request's headers; only a
//    request whose headers are complete takes a pooled thread, so slow or idle clients
//    hold none, however many they are;
//  - a deadline for a request's headers (from its first byte), and the keep-alive rules
//    of the library (5 s idle, 100 requests), both enforced by the gate;
//  - a deadline for a request's body (from its complete headers): the library's read
//    timeout is per read, so a body sent one byte every few seconds held a pooled thread
//    for as long as the client liked;
//  - a cap on the connections of one client address, and a listen backlog that absorbs
//    bursts (the library's is 5).
// Each request then goes to the library's own parser and router (Server::process_request).
#pragma once

#include <httplib.h>

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace shearcell::server {

struct ConnectionLimits {
  double header_timeout_s = 5;  ///< from the first byte of a request to its blank line
  double body_timeout_s = 10;   ///< from a request's complete headers to the end of its body
  /// Plus 1 s for each this many bytes received: a large body on a slow link keeps its
  /// time, a sender that dribbles does not.
  double min_body_rate = 64.0 * 1024;
  int max_connections_per_client = 8;
  int listen_backlog = 1024;
  std::size_t max_header_bytes = std::size_t{64} * 1024;  ///< beyond: 431, closed
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionLimits limits);
  ~GuardedServer() override;
  /// Binds like bind_to_port / bind_to_any_port and raises the listen backlog. Call after
  /// the routes and the thread pool are set (HttpApi::install).
  bool bind_port(const std::string& host, int port);
  int bind_any_port(const std::string& host);
  /// Connections refused so far because their address held the cap.
  long refused_connections() const;
  /// On a pooled thread: the request being served missed its body deadline (a route that
  /// read its body in vain answers 408; the connection is closed after the answer).
  static bool body_deadline_passed();

  struct Connection;  // a client connection between the gate and the pool

 private:
  class GatedPool;
  bool process_and_close_socket(socket_t sock) override;
  void after_bind();
  bool admit(const std::string& address);
  /// Closes a connection; with linger, first drains what the client still sends.
  void finish(Connection& c, std::chrono::milliseconds linger = {});
  void serve(const std::shared_ptr<Connection>& c);
  void park(std::shared_ptr<Connection> c);
  void start_gate(httplib::TaskQueue* pool);
  void stop_gate();
  void gate_loop();

  const ConnectionLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, int> open_by_address_;
  long refused_ = 0;

  std::mutex gate_mutex_;
  std::vector<std::shared_ptr<Connection>> arriving_;  ///< parked, not yet polled
  bool gate_running_ = false;
  httplib::TaskQueue* pool_ = nullptr;  ///< the listen loop's, while the gate runs
  std::thread gate_;
  int wake_[2] = {-1, -1};
};

}  // namespace shearcell::server
