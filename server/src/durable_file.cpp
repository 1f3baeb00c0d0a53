#include "shearcell/server/durable_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace shearcell::server {
namespace {
StoreError sys_error(const std::string& what, const std::string& path, int code = errno) {
  return StoreError(what + " " + path + ": " + std::strerror(code), code);
}

bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}
}  // namespace

void DurableFile::write_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw sys_error("cannot create", tmp);
  if (!write_all(fd, content.data(), content.size()) || ::fsync(fd) != 0) {
    const int code = errno;
    ::close(fd);
    ::unlink(tmp.c_str());  // a full disk must not leave *.tmp files behind
    throw sys_error("cannot write", tmp, code);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int code = errno;
    ::unlink(tmp.c_str());
    throw sys_error("cannot rename onto", path, code);
  }
  fsync_dir(std::filesystem::path(path).parent_path().string());
}

void DurableFile::overwrite_in_place(const std::string& path, const std::string& content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) throw sys_error("cannot open", path);
  if (!write_all(fd, content.data(), content.size()) || ::fsync(fd) != 0) {
    const int code = errno;
    ::close(fd);
    throw sys_error("cannot write", path, code);
  }
  ::close(fd);
}

void DurableFile::fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw sys_error("cannot open directory", dir);
  ::fsync(fd);
  ::close(fd);
}

void DurableFile::make_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw StoreError("cannot create directory " + dir + ": " + ec.message(), ec.value());
}

bool DurableFile::read(const std::string& path, std::string& out) {
  out.clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      ::close(fd);
      errno = saved;
      return false;
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  errno = 0;
  return true;
}

std::uint64_t DurableFile::tree_size(const std::string& dir) {
  std::uint64_t total = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code e2;
    if (it->is_regular_file(e2)) total += it->file_size(e2);
  }
  return total;
}

bool AppendFile::append_to(const std::string& path, const std::string& data, bool sync) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  bool ok = write_all(fd, data.data(), data.size());
  if (ok && sync) ok = ::fdatasync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  errno = saved;
  return ok;
}

AppendFile::AppendFile(const std::string& path) {
  open(path);
}

bool AppendFile::open(const std::string& path) {
  path_ = path;
  return append_to(path_, "", false);
}

bool AppendFile::append(const std::string& data) {
  return !path_.empty() && append_to(path_, data, false);
}

void AppendFile::sync() {
  // fdatasync flushes the file, whichever descriptor names it.
  if (!path_.empty()) append_to(path_, "", true);
}

void AppendFile::close() {
  path_.clear();
}

}  // namespace shearcell::server
