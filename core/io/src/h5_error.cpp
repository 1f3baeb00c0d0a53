#include "h5_error.h"

#include <cerrno>
#include <cstring>
#include <mutex>
#include <vector>

#include "shearcell/io/trajectory_writer.h"

namespace shearcell::io {
namespace {

// The most specific message of HDF5's error stack (the innermost frame), plus any errno
// text the file driver recorded: those are what tell "disk full" from "corrupt file".
struct StackSummary {
  std::string innermost;
  std::string system;
};

herr_t collect_frame(unsigned n, const H5E_error2_t* err, void* data) {
  auto* summary = static_cast<StackSummary*>(data);
  const std::string desc = err->desc ? err->desc : "";
  if (n == 0) summary->innermost = desc;
  if (summary->system.empty() && desc.find("errno") != std::string::npos) summary->system = desc;
  return 0;
}

StackSummary take_stack() {
  StackSummary s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_frame, &s);
  H5Eclear2(H5E_DEFAULT);
  return s;
}

bool contains(const std::string& text, const char* needle) {
  return text.find(needle) != std::string::npos;
}

}  // namespace

H5ErrorContext::H5ErrorContext(std::string path, std::string role)
    : path_(std::move(path)), role_(std::move(role)) {
  silence_library();
}

void H5ErrorContext::silence_library() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

hid_t H5ErrorContext::check(hid_t id, std::string_view what) const {
  if (id < 0) fail(what);
  return id;
}

void H5ErrorContext::check_status(herr_t status, std::string_view what) const {
  if (status < 0) fail(what);
}

void H5ErrorContext::fail(std::string_view what) const {
  const int saved_errno = errno;
  const StackSummary s = take_stack();
  const std::string all = s.innermost + " " + s.system;
  std::string reason = s.innermost.empty() ? "HDF5 reported an error" : s.innermost;
  // The file driver's messages carry the system's own words; they are what users need.
  const std::string& sys = s.system.empty() ? s.innermost : s.system;
  if (const auto at = sys.find("error message = '"); at != std::string::npos) {
    const auto from = at + 17;
    reason = sys.substr(from, sys.find('\'', from) - from);
  } else if (!s.system.empty() && s.system != s.innermost) {
    reason += " (" + s.system + ")";
  }
  std::string hint;
  if (saved_errno == ENOSPC || contains(all, "No space left")) {
    reason = "the disk is full (" + reason + ")";
    hint = "free disk space or write to another file system";
  } else if (saved_errno == EDQUOT || contains(all, "quota")) {
    hint = "the disk quota is exceeded; free space or write elsewhere";
  } else if (contains(all, "truncated file") || contains(all, "bad object header") ||
             contains(all, "signature") || contains(all, "checksum")) {
    reason = "the file is truncated or corrupt (" + reason + ")";
    hint = "it cannot be read as it is; re-run, or resume from its checkpoint";
  } else if (contains(all, "Permission denied")) {
    hint = "check the file's and the directory's permissions";
  } else if (what.starts_with("create")) {
    hint = "choose a writable location on a local disk";
  } else if (contains(all, "unable to lock file")) {
    hint = "another process has it open for writing; wait for it or use a copy";
  } else {
    hint = "check that it is a shearcell " + role_ + " and that the disk is healthy";
  }
  fail_with(what, reason, hint);
}

void H5ErrorContext::fail_with(std::string_view what, std::string_view reason,
                               std::string_view hint) const {
  throw IoError(message(what, reason, hint));
}

std::string H5ErrorContext::message(std::string_view what, std::string_view reason,
                                    std::string_view hint) const {
  std::string msg = role_ + " '" + path_ + "': cannot ";
  msg += what;
  msg += ": ";
  msg += reason;
  if (!hint.empty()) {
    msg += "; ";
    msg += hint;
  }
  return msg;
}

}  // namespace shearcell::io
