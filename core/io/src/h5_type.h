// The HDF5 memory type of each C++ element type we store; native types are exact, so a
// double written is the double read back, bit for bit.
#pragma once

#include <hdf5.h>

#include <cstdint>

namespace shearcell::io {

template <class T>
struct H5TypeOf;
template <>
struct H5TypeOf<double> {
  static hid_t get() { return H5T_NATIVE_DOUBLE; }
};
template <>
struct H5TypeOf<std::int64_t> {
  static hid_t get() { return H5T_NATIVE_INT64; }
};
template <>
struct H5TypeOf<std::uint64_t> {
  static hid_t get() { return H5T_NATIVE_UINT64; }
};
template <>
struct H5TypeOf<std::int32_t> {
  static hid_t get() { return H5T_NATIVE_INT32; }
};
template <>
struct H5TypeOf<std::uint8_t> {
  static hid_t get() { return H5T_NATIVE_UINT8; }
};

}  // namespace shearcell::io
