// The command-line options of the Slurm executor (--executor slurm, --shared-dir,
// --slurm-*), kept apart from the general ones in server_config.cpp.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shearcell/server/server_config.h"

namespace shearcell::server {

using OptionSetter = std::function<bool(const std::string&)>;

/// Adds --executor, --shared-dir and --slurm-* to the option table.
void add_slurm_options(std::map<std::string, OptionSetter>& options, ServerConfig& c);

/// After parsing: the Slurm options only with --executor slurm, which needs --shared-dir
/// (the job store moves there). A message when the combination is wrong.
std::optional<std::string> check_slurm_options(ServerConfig& c, bool data_dir_given,
                                               const std::vector<std::string>& args);

}  // namespace shearcell::server
