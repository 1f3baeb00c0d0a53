// RAII ownership of one HDF5 identifier (file, group, dataset, dataspace, type, attribute,
// property list), so that no error path leaks an open object and keeps a file locked.
#pragma once

#include <hdf5.h>

#include <utility>

namespace shearcell::io {

class H5Handle {
 public:
  H5Handle() = default;
  /// Takes ownership of `id` (a negative id is held as "empty").
  explicit H5Handle(hid_t id) : id_(id) {}
  ~H5Handle() { reset(); }
  H5Handle(H5Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}
  H5Handle& operator=(H5Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; returns the close call's status (files report failed final writes here).
  herr_t reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

}  // namespace shearcell::io
