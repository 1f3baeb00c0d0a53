// Replace a file so that a crash at any moment leaves either the old or the new version,
// never a torn one: write a temporary beside it, fsync, rename over, fsync the directory.
#pragma once

#include <string>

#include "h5_error.h"

namespace shearcell::io {

class AtomicFileReplace {
 public:
  /// `temp_path` is where the caller writes the new content.
  AtomicFileReplace(std::string target, std::string temp_path, const H5ErrorContext& ctx);
  /// Removes the temporary unless commit() succeeded.
  ~AtomicFileReplace();
  AtomicFileReplace(const AtomicFileReplace&) = delete;
  AtomicFileReplace& operator=(const AtomicFileReplace&) = delete;

  const std::string& temp_path() const { return temp_; }
  /// fsync(temp), rename(temp, target), fsync(directory). Throws IoError on failure.
  void commit();

 private:
  std::string target_, temp_;
  const H5ErrorContext& ctx_;
  bool committed_ = false;
};

}  // namespace shearcell::io
