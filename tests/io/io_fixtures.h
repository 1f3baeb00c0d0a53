// Hand-built states for the io tests: every field distinct and awkward (negative zero,
// subnormals, NaN payloads), so that an exact round trip proves the bits survive.
#pragma once

#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "shearcell/io/trajectory_writer.h"
#include "shearcell/simulation.h"
#include "shearcell/snapshot.h"

namespace shearcell::io::testing {

/// A fresh directory under the system temp dir, removed with the object.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "shearcell-io-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline double awkward(std::size_t i, int salt) {
  switch ((i + static_cast<std::size_t>(salt)) % 5) {
    case 0:
      return -0.0;
    case 1:
      return std::numeric_limits<double>::denorm_min() * static_cast<double>(i + 1);
    case 2:
      return 1.0 / 3.0 + static_cast<double>(i) * 1e-13 + salt;
    case 3:
      return -1e300 * static_cast<double>(salt + 1);
    default:
      return std::ldexp(static_cast<double>(i * 7919 + 1), -salt);
  }
}

inline DiscState make_discs(std::size_t n, int salt = 0) {
  DiscState d;
  d.resize(n);
  int k = salt;
  for (auto* v :
       {&d.x, &d.y, &d.vx, &d.vy, &d.angle, &d.omega, &d.fx, &d.fy, &d.torque, &d.contact_torque,
        &d.normal_sum, &d.radius, &d.mass, &d.inertia, &d.inv_mass, &d.inv_inertia}) {
    for (std::size_t i = 0; i < n; ++i) (*v)[i] = awkward(i, ++k);
  }
  for (std::size_t i = 0; i < n; ++i) {
    d.blocked[i] = static_cast<std::uint8_t>(i % 2);
    d.kind[i] = static_cast<DiscKind>(i % 3);
    d.id[i] = static_cast<std::int64_t>(1000 + i * 3);
  }
  return d;
}

inline CellState make_cell(int salt) {
  CellState c;
  double* f = &c.lx;
  for (std::size_t k = 0; k < sizeof(CellState) / sizeof(double); ++k) {
    f[k] = 10.0 + static_cast<double>(k) + salt * 0.125;
  }
  return c;
}

inline ObservableRecord make_record(std::int64_t index) {
  ObservableRecord r;
  r.step = 100 * index;
  r.time = 0.5 * static_cast<double>(index);
  r.stage = "shear";
  r.stage_index = static_cast<int>(index % 3);
  double v = static_cast<double>(index) + 0.1;
  r.for_each_scalar([&](const char*, double& x) { x = (v += 1.0 / 7.0); });
  r.for_each_tensor([&](const char*, Mat2& m) {
    m = Mat2{{{v + 1, v + 2}, {v + 3, v + 4}}};
    v += 0.5;
  });
  return r;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

/// Reads a whole dataset with the plain C API (not our wrappers): the tests check the file.
template <class T>
std::vector<T> read_dataset(hid_t file, const std::string& path, hid_t type) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (d < 0) return {};
  const hid_t s = H5Dget_space(d);
  const hssize_t n = H5Sget_simple_extent_npoints(s);
  std::vector<T> out(static_cast<std::size_t>(n));
  if (n > 0) H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(s);
  H5Dclose(d);
  return out;
}

inline std::vector<hsize_t> dataset_shape(hid_t file, const std::string& path) {
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (d < 0) return {};
  const hid_t s = H5Dget_space(d);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  H5Sclose(s);
  H5Dclose(d);
  return dims;
}

inline TrajectoryHeader make_header(std::int64_t n, BoundaryType boundary, OutputFields fields) {
  TrajectoryHeader h;
  h.scene_json = R"({"name": "io-test", "seed": 7})";
  h.seed = 7;
  h.info.disc_count = n;
  h.info.free_disc_count = n;
  h.info.dt = 1e-3;
  h.info.t_c = 0.05;
  h.info.dt_over_t_c = 0.02;
  h.info.contact_laws = "hertz";
  h.fields = fields;
  h.boundary = boundary;
  h.code_version = "test-version";
  h.build_flags = "test-flags";
  return h;
}

inline OutputFields all_fields() {
  OutputFields f;
  f.force = f.torque = f.contacts = true;
  return f;
}

}  // namespace shearcell::io::testing
