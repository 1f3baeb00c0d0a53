// A raw TCP connection to the daemon from a chosen loopback source address (127.0.0.x):
// the tests of per-address caps and slow clients stand for many hosts with it.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

namespace shearcell::server::test {

/// A connected socket from `source` to 127.0.0.1:port, or -1.
inline int connect_from(const std::string& source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  ::inet_pton(AF_INET, source.c_str(), &local.sin_addr);
  sockaddr_in server{};
  server.sin_family = AF_INET;
  server.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &server.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&server), sizeof server) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Closes every connection and returns how many the server had already closed (readable
/// with nothing to read): what the tests of the header deadline count.
inline int close_and_count_closed_by_server(const std::vector<int>& fds) {
  int closed = 0;
  for (int fd : fds) {
    char c;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) == 1 && ::recv(fd, &c, 1, MSG_DONTWAIT) <= 0) ++closed;
    ::close(fd);
  }
  return closed;
}

}  // namespace shearcell::server::test
