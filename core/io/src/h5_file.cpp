#include "h5_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace shearcell::io {
namespace {

namespace fs = std::filesystem;

H5Handle latest_format_fapl(const H5ErrorContext& ctx) {
  H5Handle fapl(ctx.check(H5Pcreate(H5P_FILE_ACCESS), "create file access properties"));
  ctx.check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
                   "select the HDF5 1.10 file format");
  return fapl;
}

}  // namespace

void H5File::check_creatable(const H5ErrorContext& ctx) {
  const fs::path p(ctx.path());
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    ctx.fail_with("create the file", "the directory '" + dir.string() + "' does not exist",
                  "create it first or choose another path");
  }
  if (!fs::is_directory(dir, ec)) {
    ctx.fail_with("create the file", "'" + dir.string() + "' is not a directory",
                  "choose another path");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    ctx.fail_with(
        "create the file",
        "the directory '" + dir.string() + "' is not writable (" + std::strerror(errno) + ")",
        "choose a writable directory or fix its permissions");
  }
  if (fs::is_directory(p, ec)) {
    ctx.fail_with("create the file", "a directory of that name exists", "choose another path");
  }
}

namespace {

void check_openable(const H5ErrorContext& ctx) {
  const fs::path p(ctx.path());
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    ctx.fail_with("open the file", "it does not exist", "check the path");
  }
  if (fs::is_directory(p, ec)) {
    ctx.fail_with("open the file", "it is a directory", "give the path of a file");
  }
  if (::access(p.c_str(), R_OK) != 0) {
    ctx.fail_with("open the file", std::string("it is not readable (") + std::strerror(errno) + ")",
                  "check its permissions");
  }
  const htri_t is_hdf5 = H5Fis_hdf5(p.c_str());
  H5Eclear2(H5E_DEFAULT);
  if (is_hdf5 == 0) {
    ctx.fail_with("open the file", "it is not an HDF5 file",
                  "give a trajectory (.h5) or a checkpoint (.ckpt) written by shearcell");
  }
}

}  // namespace

H5File H5File::create(const H5ErrorContext& ctx) {
  check_creatable(ctx);
  H5Handle fapl = latest_format_fapl(ctx);
  errno = 0;
  H5Handle file(ctx.check(H5Fcreate(ctx.path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                          "create the file"));
  return H5File(ctx, std::move(file), false);
}

H5File H5File::open(const H5ErrorContext& ctx, Access access) {
  check_openable(ctx);
  H5Handle fapl = latest_format_fapl(ctx);
  if (access == Access::read) {
    hid_t id = H5Fopen(ctx.path().c_str(), H5F_ACC_RDONLY, fapl.get());
    if (id >= 0) return H5File(ctx, H5Handle(id), false);
    H5Eclear2(H5E_DEFAULT);
    id = H5Fopen(ctx.path().c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get());
    return H5File(ctx, H5Handle(ctx.check(id, "open the file")), true);
  }
  // The private property h5clear uses: a killed SWMR writer leaves the superblock marked
  // "open for writing", while the SWMR write ordering kept everything flushed consistent.
  hbool_t clear = true;
  if (H5Pexist(fapl.get(), "clear_status_flags") > 0) {
    H5Pset(fapl.get(), "clear_status_flags", &clear);
  }
  H5Eclear2(H5E_DEFAULT);
  const hid_t id = H5Fopen(ctx.path().c_str(), H5F_ACC_RDWR, fapl.get());
  return H5File(ctx, H5Handle(ctx.check(id, "open the file for writing")), false);
}

void H5File::start_swmr_write() {
  ctx_.check_status(H5Fstart_swmr_write(file_.get()), "start SWMR writing");
}

void H5File::flush() {
  errno = 0;
  ctx_.check_status(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush the file to disk");
}

void H5File::close() {
  if (!file_.valid()) return;
  errno = 0;
  const herr_t status = file_.reset();
  ctx_.check_status(status, "close the file");
}

}  // namespace shearcell::io
