// Typed access to the attributes, groups and whole (non-extendable) datasets of one HDF5
// object. Non-owning: the caller keeps the object open.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "h5_error.h"
#include "h5_handle.h"
#include "h5_type.h"

namespace shearcell::io {

class H5Location {
 public:
  H5Location(hid_t id, const H5ErrorContext& ctx) : id_(id), ctx_(&ctx) {}

  hid_t id() const { return id_; }
  bool has(const std::string& name) const;  ///< a link (group or dataset) of that name
  bool has_attribute(const std::string& name) const;
  bool is_group(const std::string& name) const;

  H5Handle create_group(const std::string& name) const;
  H5Handle open_group(const std::string& name) const;
  H5Handle open_dataset(const std::string& name) const;
  /// A hard link: H5MD shares one step/time dataset between elements sampled together.
  void link(hid_t target, const std::string& name) const;

  // Attributes. Strings are variable-length UTF-8 (h5py reads them as str); string lists
  // are fixed-length, as H5MD asks for box/boundary.
  void set(const std::string& name, const std::string& value) const;
  void set(const std::string& name, const char* value) const { set(name, std::string(value)); }
  void set(const std::string& name, double value) const;
  void set(const std::string& name, std::int64_t value) const;
  void set(const std::string& name, std::uint64_t value) const;
  void set(const std::string& name, const std::vector<std::int32_t>& values) const;
  void set(const std::string& name, const std::vector<std::string>& values) const;

  std::string get_string(const std::string& name) const;
  double get_double(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  std::uint64_t get_uint(const std::string& name) const;

  /// Whole 1-D or N-D datasets (contiguous, or chunked when compressing).
  template <class T>
  void write(const std::string& name, const std::vector<T>& values,
             const std::vector<hsize_t>& shape = {}) const {
    write_raw(name, H5TypeOf<T>::get(), values.data(), values.size(), shape);
  }
  template <class T>
  std::vector<T> read(const std::string& name) const {
    std::vector<T> out(element_count(name));
    read_raw(name, H5TypeOf<T>::get(), out.data());
    return out;
  }
  /// Element count and shape of a dataset.
  std::size_t element_count(const std::string& name) const;
  std::vector<hsize_t> shape(const std::string& name) const;

 private:
  void write_raw(const std::string& name, hid_t type, const void* data, std::size_t count,
                 const std::vector<hsize_t>& shape) const;
  void read_raw(const std::string& name, hid_t type, void* data) const;
  void write_attribute(const std::string& name, hid_t type, hid_t space, const void* data) const;
  H5Handle open_attribute(const std::string& name) const;

  hid_t id_;
  const H5ErrorContext* ctx_;
};

}  // namespace shearcell::io
