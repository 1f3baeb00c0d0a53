// Turns HDF5 failures into IoError messages a user can act on: which file, what failed,
// the innermost HDF5 reason (disk full, truncated file, ...) and what to do about it.
#pragma once

#include <hdf5.h>

#include <string>
#include <string_view>

namespace shearcell::io {

class H5ErrorContext {
 public:
  /// role: "trajectory", "checkpoint" or "file", used in messages.
  H5ErrorContext(std::string path, std::string role);

  /// Silences HDF5's own error printing, once per process: our messages replace it.
  static void silence_library();

  const std::string& path() const { return path_; }
  const std::string& role() const { return role_; }

  /// Throws IoError("cannot <what> ...") when `id` < 0, else returns it.
  hid_t check(hid_t id, std::string_view what) const;
  void check_status(herr_t status, std::string_view what) const;
  /// Throws IoError for a failure HDF5 just reported, with its innermost reason.
  [[noreturn]] void fail(std::string_view what) const;
  /// Throws IoError with our own reason and hint (no HDF5 stack involved).
  [[noreturn]] void fail_with(std::string_view what, std::string_view reason,
                              std::string_view hint) const;
  /// fail_with's message: "<role> '<path>': cannot <what>: <reason>; <hint>".
  std::string message(std::string_view what, std::string_view reason, std::string_view hint) const;

 private:
  std::string path_, role_;
};

}  // namespace shearcell::io
