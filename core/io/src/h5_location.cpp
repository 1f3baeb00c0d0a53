#include "h5_location.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <numeric>

namespace shearcell::io {

bool H5Location::has(const std::string& name) const {
  // H5Lexists fails on a missing intermediate group, which for us also means "absent".
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string prefix = name.substr(0, pos);
    const htri_t e = H5Lexists(id_, prefix.c_str(), H5P_DEFAULT);
    if (e <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (pos == std::string::npos) return true;
  }
}

bool H5Location::has_attribute(const std::string& name) const {
  const htri_t e = H5Aexists(id_, name.c_str());
  H5Eclear2(H5E_DEFAULT);
  return e > 0;
}

bool H5Location::is_group(const std::string& name) const {
  if (!has(name)) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name(id_, name.c_str(), &info, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  return info.type == H5O_TYPE_GROUP;
}

H5Handle H5Location::create_group(const std::string& name) const {
  return H5Handle(ctx_->check(H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                              "create group " + name));
}

H5Handle H5Location::open_group(const std::string& name) const {
  return H5Handle(ctx_->check(H5Gopen2(id_, name.c_str(), H5P_DEFAULT), "open group " + name));
}

H5Handle H5Location::open_dataset(const std::string& name) const {
  return H5Handle(ctx_->check(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), "open dataset " + name));
}

void H5Location::link(hid_t target, const std::string& name) const {
  ctx_->check_status(H5Lcreate_hard(target, ".", id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                     "link " + name);
}

void H5Location::write_attribute(const std::string& name, hid_t type, hid_t space,
                                 const void* data) const {
  if (has_attribute(name)) H5Adelete(id_, name.c_str());
  H5Handle attr(ctx_->check(H5Acreate2(id_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                            "create attribute " + name));
  ctx_->check_status(H5Awrite(attr.get(), type, data), "write attribute " + name);
}

void H5Location::set(const std::string& name, const std::string& value) const {
  H5Handle type(ctx_->check(H5Tcopy(H5T_C_S1), "make a string type"));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  H5Handle space(ctx_->check(H5Screate(H5S_SCALAR), "make a dataspace"));
  const char* p = value.c_str();
  write_attribute(name, type.get(), space.get(), &p);
}

void H5Location::set(const std::string& name, double value) const {
  H5Handle space(ctx_->check(H5Screate(H5S_SCALAR), "make a dataspace"));
  write_attribute(name, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void H5Location::set(const std::string& name, std::int64_t value) const {
  H5Handle space(ctx_->check(H5Screate(H5S_SCALAR), "make a dataspace"));
  write_attribute(name, H5T_NATIVE_INT64, space.get(), &value);
}

void H5Location::set(const std::string& name, std::uint64_t value) const {
  H5Handle space(ctx_->check(H5Screate(H5S_SCALAR), "make a dataspace"));
  write_attribute(name, H5T_NATIVE_UINT64, space.get(), &value);
}

void H5Location::set(const std::string& name, const std::vector<std::int32_t>& values) const {
  const hsize_t n = values.size();
  H5Handle space(ctx_->check(H5Screate_simple(1, &n, nullptr), "make a dataspace"));
  write_attribute(name, H5T_NATIVE_INT32, space.get(), values.data());
}

void H5Location::set(const std::string& name, const std::vector<std::string>& values) const {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size() + 1);
  std::vector<char> buf(width * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::copy(values[i].begin(), values[i].end(), buf.begin() + static_cast<long>(i * width));
  }
  H5Handle type(ctx_->check(H5Tcopy(H5T_C_S1), "make a string type"));
  H5Tset_size(type.get(), width);
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  const hsize_t n = values.size();
  H5Handle space(ctx_->check(H5Screate_simple(1, &n, nullptr), "make a dataspace"));
  write_attribute(name, type.get(), space.get(), buf.data());
}

H5Handle H5Location::open_attribute(const std::string& name) const {
  if (!has_attribute(name)) {
    ctx_->fail_with("read attribute " + name, "it is missing",
                    "the file is not a complete shearcell " + ctx_->role());
  }
  return H5Handle(ctx_->check(H5Aopen(id_, name.c_str(), H5P_DEFAULT), "open attribute " + name));
}

std::string H5Location::get_string(const std::string& name) const {
  H5Handle attr = open_attribute(name);
  H5Handle type(ctx_->check(H5Aget_type(attr.get()), "read the type of attribute " + name));
  if (H5Tget_class(type.get()) != H5T_STRING) {
    ctx_->fail_with("read attribute " + name, "it is not a string", "");
  }
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Handle mem(ctx_->check(H5Tcopy(H5T_C_S1), "make a string type"));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* p = nullptr;
    ctx_->check_status(H5Aread(attr.get(), mem.get(), &p), "read attribute " + name);
    std::string out = p ? p : "";
    H5free_memory(p);
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  ctx_->check_status(H5Aread(attr.get(), type.get(), out.data()), "read attribute " + name);
  out.resize(std::strlen(out.c_str()));
  return out;
}

double H5Location::get_double(const std::string& name) const {
  H5Handle attr = open_attribute(name);
  double v = 0;
  ctx_->check_status(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
  return v;
}

std::int64_t H5Location::get_int(const std::string& name) const {
  H5Handle attr = open_attribute(name);
  std::int64_t v = 0;
  ctx_->check_status(H5Aread(attr.get(), H5T_NATIVE_INT64, &v), "read attribute " + name);
  return v;
}

std::uint64_t H5Location::get_uint(const std::string& name) const {
  H5Handle attr = open_attribute(name);
  std::uint64_t v = 0;
  ctx_->check_status(H5Aread(attr.get(), H5T_NATIVE_UINT64, &v), "read attribute " + name);
  return v;
}

void H5Location::write_raw(const std::string& name, hid_t type, const void* data, std::size_t count,
                           const std::vector<hsize_t>& shape) const {
  std::vector<hsize_t> dims = shape.empty() ? std::vector<hsize_t>{count} : shape;
  H5Handle space(ctx_->check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                             "make the dataspace of " + name));
  H5Handle dset(ctx_->check(
      H5Dcreate2(id_, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "create dataset " + name));
  // HDF5 wants a valid pointer even for an empty selection.
  static const double dummy = 0;
  errno = 0;
  ctx_->check_status(
      H5Dwrite(dset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, count ? data : &dummy),
      "write dataset " + name);
}

void H5Location::read_raw(const std::string& name, hid_t type, void* data) const {
  H5Handle dset = open_dataset(name);
  double dummy = 0;
  ctx_->check_status(H5Dread(dset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data ? data : &dummy),
                     "read dataset " + name);
}

std::vector<hsize_t> H5Location::shape(const std::string& name) const {
  H5Handle dset = open_dataset(name);
  H5Handle space(ctx_->check(H5Dget_space(dset.get()), "read the shape of " + name));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::size_t H5Location::element_count(const std::string& name) const {
  const auto dims = shape(name);
  return static_cast<std::size_t>(
      std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>()));
}

}  // namespace shearcell::io
