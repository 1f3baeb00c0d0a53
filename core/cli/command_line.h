// The arguments of one subcommand: positionals and --options (with or without a value),
// checked against what the subcommand accepts, so that typos are errors, not ignored.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace shearcell::cli {

/// A command-line mistake; main() prints it with the subcommand's usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CommandLine {
 public:
  /// valued: options that take a value (--out FILE or --out=FILE); flags: those that don't.
  CommandLine(const std::vector<std::string>& args, const std::set<std::string>& valued,
              const std::set<std::string>& flags);

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  /// An integer option within [min, max]; throws UsageError otherwise.
  std::optional<long long> integer(const std::string& name, long long min, long long max) const;

 private:
  std::vector<std::string> positionals_;
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

}  // namespace shearcell::cli
