// The few file operations durability rests on: atomic replacement (write, fsync, rename,
// fsync the directory) and append-only logs. Errors throw StoreError naming the path.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace shearcell::server {

/// A store operation that failed, with the OS error (errno) that says why: ENOSPC and
/// EDQUOT mean a full disk, EMFILE/ENFILE exhausted descriptors, EROFS/EACCES an
/// unwritable directory. The message names the path.
class StoreError : public std::runtime_error {
 public:
  StoreError(const std::string& what, int os_error)
      : std::runtime_error(what), os_error_(os_error) {}
  int os_error() const { return os_error_; }

 private:
  int os_error_;
};

class DurableFile {
 public:
  static void write_atomic(const std::string& path, const std::string& content);
  /// Truncates and rewrites an existing file: not atomic, but it reuses the blocks the
  /// truncation frees, so it works on a full disk where write_atomic cannot.
  static void overwrite_in_place(const std::string& path, const std::string& content);
  static void fsync_dir(const std::string& dir);
  static void make_dir(const std::string& dir);  ///< mkdir -p
  /// false with errno set (ENOENT when missing) when the file cannot be read.
  static bool read(const std::string& path, std::string& out);
  /// Bytes of all regular files under dir (the store's disk usage).
  static std::uint64_t tree_size(const std::string& dir);
};

/// An append-only file, opened for each append and closed again (a daemon that knows
/// thousands of jobs must not hold a descriptor per job); each append is one write(2) on
/// an O_APPEND descriptor, so lines never interleave.
class AppendFile {
 public:
  AppendFile() = default;
  explicit AppendFile(const std::string& path);
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  /// Remembers the path and creates the file; false (errno set) when it cannot.
  bool open(const std::string& path);
  bool append(const std::string& data);
  void sync();
  void close();  ///< forgets the path: later appends do nothing
  /// One append to path (created if missing); sync: fdatasync before closing. On failure
  /// returns false with errno set.
  static bool append_to(const std::string& path, const std::string& data, bool sync);

 private:
  std::string path_;
};

}  // namespace shearcell::server
