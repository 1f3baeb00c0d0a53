#include "command_line.h"

#include <charconv>

namespace shearcell::cli {

CommandLine::CommandLine(const std::vector<std::string>& args, const std::set<std::string>& valued,
                         const std::set<std::string>& flags) {
  bool only_positionals = false;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (only_positionals || a.size() < 2 || a[0] != '-') {
      positionals_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positionals = true;
      continue;
    }
    std::string name = a, val;
    bool has_value = false;
    if (const auto eq = a.find('='); eq != std::string::npos) {
      name = a.substr(0, eq);
      val = a.substr(eq + 1);
      has_value = true;
    }
    if (name == "-h") name = "--help";
    if (valued.count(name)) {
      if (!has_value) {
        if (k + 1 >= args.size()) throw UsageError(name + " needs a value");
        val = args[++k];
      }
      if (values_.count(name)) throw UsageError(name + " is given twice");
      values_[name] = val;
    } else if (flags.count(name)) {
      if (has_value) throw UsageError(name + " takes no value");
      flags_.insert(name);
    } else {
      throw UsageError("unknown option " + name);
    }
  }
}

std::optional<std::string> CommandLine::value(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::optional<long long> CommandLine::integer(const std::string& name, long long min,
                                              long long max) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  long long out = 0;
  const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || end != v->data() + v->size() || out < min || out > max) {
    throw UsageError(name + " must be an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got '" + *v + "'");
  }
  return out;
}

}  // namespace shearcell::cli
