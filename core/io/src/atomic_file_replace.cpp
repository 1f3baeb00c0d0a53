#include "atomic_file_replace.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace shearcell::io {
namespace {

bool fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

AtomicFileReplace::AtomicFileReplace(std::string target, std::string temp_path,
                                     const H5ErrorContext& ctx)
    : target_(std::move(target)), temp_(std::move(temp_path)), ctx_(ctx) {}

AtomicFileReplace::~AtomicFileReplace() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicFileReplace::commit() {
  // HDF5's POSIX driver never fsyncs: without this the rename could reach the disk before
  // the data, and a power cut would leave an empty checkpoint under the real name.
  if (!fsync_path(temp_, O_RDONLY)) {
    ctx_.fail_with("write it", "fsync of '" + temp_ + "' failed (" + std::strerror(errno) + ")",
                   "check the disk; the previous checkpoint is intact");
  }
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    ctx_.fail_with("write it",
                   "renaming '" + temp_ + "' over it failed (" + std::strerror(errno) + ")",
                   "check the directory's permissions; the previous checkpoint is intact");
  }
  committed_ = true;
  std::filesystem::path dir = std::filesystem::path(target_).parent_path();
  if (dir.empty()) dir = ".";
  fsync_path(dir.string(), O_RDONLY | O_DIRECTORY);  // best effort: the rename is done
}

}  // namespace shearcell::io
