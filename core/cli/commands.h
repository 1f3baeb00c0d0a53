// The subcommands of `shearcell`; each returns its exit code (exit_code.h).
#pragma once

#include <string>
#include <vector>

namespace shearcell::cli {

int run_command(const std::vector<std::string>& args);
int validate_command(const std::vector<std::string>& args);
int info_command(const std::vector<std::string>& args);

extern const char* const run_usage;
extern const char* const validate_usage;
extern const char* const info_usage;

}  // namespace shearcell::cli
