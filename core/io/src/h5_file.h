// One open HDF5 file, with the checks that give clear errors before HDF5 gives obscure
// ones (missing file, not HDF5, unwritable directory), crash-tolerant opening, and SWMR.
#pragma once

#include <string>

#include "h5_error.h"
#include "h5_handle.h"

namespace shearcell::io {

class H5File {
 public:
  enum class Access { read, read_write };

  /// Creates (truncating) the file in the 1.10 format (needed for SWMR and large attributes).
  static H5File create(const H5ErrorContext& ctx);
  /// The checks create() makes first: the directory exists, is one, and is writable.
  static void check_creatable(const H5ErrorContext& ctx);
  /// Opens an existing file. Reading falls back to SWMR reading, which is what opens a file
  /// whose writer is still running or was killed; read_write clears the "open for writing"
  /// flags a killed writer leaves behind (the SWMR protocol kept the content consistent).
  static H5File open(const H5ErrorContext& ctx, Access access);

  H5File(H5File&&) noexcept = default;
  H5File& operator=(H5File&&) noexcept = default;
  ~H5File() = default;

  hid_t id() const { return file_.get(); }
  const H5ErrorContext& context() const { return ctx_; }
  bool is_open() const { return file_.valid(); }
  /// True when a plain open failed and SWMR reading was needed (writer running or killed).
  bool opened_as_swmr_reader() const { return swmr_reader_; }

  /// From here on only appends and raw-data writes: readers always see a consistent file.
  void start_swmr_write();
  void flush();
  /// Closes and reports a failure of the final writes (a plain destructor cannot).
  void close();

 private:
  H5File(H5ErrorContext ctx, H5Handle file, bool swmr_reader)
      : ctx_(std::move(ctx)), file_(std::move(file)), swmr_reader_(swmr_reader) {}
  H5ErrorContext ctx_;
  H5Handle file_;
  bool swmr_reader_ = false;
};

}  // namespace shearcell::io
