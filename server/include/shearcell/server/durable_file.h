// The few file operations durability rests on: atomic replacement (write, fsync, rename,
// fsync the directory) and append-only logs. Errors throw std::runtime_error naming the path.
#pragma once

#include <cstdint>
#include <string>

namespace shearcell::server {

class DurableFile {
 public:
  static void write_atomic(const std::string& path, const std::string& content);
  static void fsync_dir(const std::string& dir);
  static void make_dir(const std::string& dir);  ///< mkdir -p
  static bool read(const std::string& path, std::string& out);
  /// Bytes of all regular files under dir (the store's disk usage).
  static std::uint64_t tree_size(const std::string& dir);
};

/// An append-only file kept open; each append is one write(2) so lines never interleave.
class AppendFile {
 public:
  AppendFile() = default;
  explicit AppendFile(const std::string& path);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  bool open(const std::string& path);
  bool append(const std::string& data);
  void sync();
  void close();

 private:
  int fd_ = -1;
};

}  // namespace shearcell::server
