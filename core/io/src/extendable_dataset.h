// A chunked dataset that grows along its first (time or contact) axis: the storage of every
// time-dependent H5MD element. Rows are appended whole, so that each flush publishes
// complete rows, and truncation drops rows beyond a resume point.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "h5_error.h"
#include "h5_handle.h"
#include "h5_type.h"

namespace shearcell::io {

struct ChunkPolicy {
  hsize_t rows = 1;           ///< rows per chunk along the growing axis
  int deflate = 0;            ///< 0: no filter; 1-9: shuffle + deflate at that level
  hsize_t max_row_elems = 0;  ///< split a row's first inner axis to bound chunk size (0: no)
};

class ExtendableDataset {
 public:
  ExtendableDataset() = default;
  /// Creates `name` under `loc` with shape [0][row_shape...], unlimited along the first axis.
  static ExtendableDataset create(hid_t loc, const std::string& name, hid_t type,
                                  const std::vector<hsize_t>& row_shape, const ChunkPolicy& chunk,
                                  const H5ErrorContext& ctx);
  static ExtendableDataset open(hid_t loc, const std::string& name, const H5ErrorContext& ctx);

  bool valid() const { return dset_.valid(); }
  hid_t id() const { return dset_.get(); }
  hsize_t rows() const { return rows_; }
  hsize_t row_elements() const;

  /// Appends `count` rows from `data` (row-major, count * row_elements elements of `type`).
  void append(const void* data, hsize_t count, hid_t type);
  template <class T>
  void append(const std::vector<T>& data) {
    append(data.data(), row_elements() ? data.size() / row_elements() : 0, H5TypeOf<T>::get());
  }
  template <class T>
  void append_one(const T& value) {
    append(&value, 1, H5TypeOf<T>::get());
  }
  /// Reads `count` rows starting at `first`.
  void read(hsize_t first, hsize_t count, void* out, hid_t type) const;
  template <class T>
  std::vector<T> read(hsize_t first, hsize_t count) const {
    std::vector<T> out(count * row_elements());
    read(first, count, out.data(), H5TypeOf<T>::get());
    return out;
  }
  /// Drops the rows from `rows` on (resume); never grows.
  void truncate(hsize_t rows);
  void close() { dset_.reset(); }

 private:
  struct RowSelection {
    H5Handle file_space, memory_space;
  };
  /// Rows [first, first + count) of the dataset as it is now, and a matching memory space.
  RowSelection select_rows(hsize_t first, hsize_t count) const;

  H5Handle dset_;
  std::vector<hsize_t> row_shape_;
  hsize_t rows_ = 0;
  const H5ErrorContext* ctx_ = nullptr;
  std::string name_;
};

}  // namespace shearcell::io
