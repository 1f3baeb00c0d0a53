#include "slurm_options.h"

#include <charconv>
#include <filesystem>
#include <regex>

namespace shearcell::server {
namespace {

bool slurm_name(const std::string& v) {
  static const std::regex re("^[A-Za-z0-9_.-]{1,64}$");
  return std::regex_match(v, re);
}

}  // namespace

void add_slurm_options(std::map<std::string, OptionSetter>& options, ServerConfig& c) {
  options["--executor"] = [&c](const std::string& v) {
    c.executor = v;
    return v == "local" || v == "slurm";
  };
  options["--shared-dir"] = [&c](const std::string& v) {
    c.slurm.shared_dir = v;
    return !v.empty();
  };
  options["--slurm-partition"] = [&c](const std::string& v) {
    c.slurm.partition = v;
    return slurm_name(v);
  };
  options["--slurm-account"] = [&c](const std::string& v) {
    c.slurm.account = v;
    return slurm_name(v);
  };
  options["--slurm-time-limit"] = [&c](const std::string& v) {
    // sbatch --time: M, M:S, H:M:S, D-H, D-H:M, D-H:M:S
    static const std::regex re("^([0-9]+-)?[0-9]+(:[0-9]+){0,2}$");
    c.slurm.time_limit = v;
    return std::regex_match(v, re) && v != "0";
  };
  options["--slurm-poll-s"] = [&c](const std::string& v) {
    double x = 0;
    auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (ec != std::errc() || p != v.data() + v.size() || !(x >= 0.05 && x <= 60)) return false;
    c.slurm.poll_s = x;
    return true;
  };
  options["--slurm-runner"] = [&c](const std::string& v) {
    c.slurm.runner = v;
    return !v.empty();
  };
}

std::optional<std::string> check_slurm_options(ServerConfig& c, bool data_dir_given,
                                               const std::vector<std::string>& args) {
  if (c.executor != "slurm") {
    for (const auto& a : args)
      if (a.rfind("--slurm-", 0) == 0 || a.rfind("--shared-dir", 0) == 0)
        return "option " + a.substr(0, a.find('=')) + " needs --executor slurm";
    return std::nullopt;
  }
  if (c.slurm.shared_dir.empty())
    return "--executor slurm needs --shared-dir DIR: a directory every compute node sees, "
           "where the job directories live";
  namespace fs = std::filesystem;
  auto same = [](const std::string& a, const std::string& b) {
    std::error_code ec;  // "/a" and "/a/" are one directory
    return (fs::weakly_canonical(a, ec) / "").lexically_normal() ==
           (fs::weakly_canonical(b, ec) / "").lexically_normal();
  };
  if (data_dir_given && !same(c.data_dir, c.slurm.shared_dir))
    return "with --executor slurm the job store lives in --shared-dir (" + c.slurm.shared_dir +
           "); drop --data-dir " + c.data_dir + " or give the same directory";
  c.data_dir = c.slurm.shared_dir;
  return std::nullopt;
}

}  // namespace shearcell::server
