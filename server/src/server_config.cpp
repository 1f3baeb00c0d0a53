#include "shearcell/server/server_config.h"

#include <charconv>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "slurm_options.h"

namespace shearcell::server {
namespace {

template <class T>
bool parse_number(const std::string& text, T& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

bool parse_double(const std::string& text, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(text, &used);
    return used == text.size();
  } catch (...) {
    return false;
  }
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

}  // namespace

std::string usage_text() {
  return "usage: shearcelld [--port P] [--bind ADDR] [--data-dir DIR] [--workers W]\n"
         "                  [--threads-per-job T] [--worker-nice 0-19] [--allow-oversubscribe]\n"
         "                  [--token-file F]\n"
         "                  [--max-queue N] [--max-particles N] [--max-steps N]\n"
         "                  [--max-body-bytes N] [--max-streams N] [--http-threads N]\n"
         "                  [--retain-days D] [--max-disk BYTES] [--heartbeat-s S]\n"
         "                  [--max-scene-steps N (1e9)] [--max-output-bytes B (1e10)]\n"
         "                  [--max-job-seconds S (604800; 0 = none)]\n"
         "                  [--header-timeout-s S (5)] [--body-timeout-s S (10)]\n"
         "                  [--max-connections-per-client N (8)]\n"
         "                  [--log-level debug|info|warn|error] [--web-dir DIR]\n"
         "                  [--executor local|slurm] [--shared-dir DIR] [--slurm-partition P]\n"
         "                  [--slurm-account A] [--slurm-time-limit T] [--slurm-poll-s S]\n"
         "                  [--slurm-runner PATH]   (docs/cluster.md)\n"
         "defaults: 127.0.0.1:8080, ./data, 1 worker x 1 thread at nice +10; port 0 = ephemeral\n";
}

ParsedCommandLine parse_command_line(const std::vector<std::string>& args,
                                     unsigned hardware_threads) {
  ParsedCommandLine out;
  ServerConfig c;
  auto fail = [&](std::string msg) {
    out.config.reset();
    out.message = std::move(msg);
    return out;
  };
  using Setter = std::function<bool(const std::string&)>;
  auto positive_size = [](std::size_t& field) {
    return Setter([&field](const std::string& v) {
      std::size_t x = 0;
      if (!parse_number(v, x) || x == 0) return false;
      field = x;
      return true;
    });
  };
  auto positive_int = [](int& field, int lo) {
    return Setter([&field, lo](const std::string& v) {
      int x = 0;
      if (!parse_number(v, x) || x < lo) return false;
      field = x;
      return true;
    });
  };
  auto positive_i64 = [](std::int64_t& field) {
    return Setter([&field](const std::string& v) {
      std::int64_t x = 0;
      if (!parse_number(v, x) || x <= 0) return false;
      field = x;
      return true;
    });
  };
  std::map<std::string, Setter> options{
      {"--port", Setter([&](const std::string& v) {
         int x = 0;
         if (!parse_number(v, x) || x < 0 || x > 65535) return false;
         c.port = x;
         return true;
       })},
      {"--bind", Setter([&](const std::string& v) {
         c.bind = v;
         return !v.empty();
       })},
      {"--data-dir", Setter([&](const std::string& v) {
         c.data_dir = v;
         return !v.empty();
       })},
      {"--workers", positive_int(c.workers, 1)},
      {"--threads-per-job", positive_int(c.threads_per_job, 1)},
      {"--worker-nice", Setter([&](const std::string& v) {
         int x = -1;
         if (!parse_number(v, x) || x < 0 || x > 19) return false;
         c.worker_nice = x;
         return true;
       })},
      {"--token-file", Setter([&](const std::string& v) {
         c.token_file = v;
         return !v.empty();
       })},
      {"--max-queue", positive_size(c.max_queue)},
      {"--max-particles", positive_i64(c.max_particles)},
      {"--max-steps", positive_i64(c.max_steps)},
      {"--max-body-bytes", positive_size(c.max_body_bytes)},
      {"--max-scene-steps", Setter([&](const std::string& v) {
         return parse_double(v, c.max_scene_steps) && c.max_scene_steps >= 1;
       })},
      {"--max-output-bytes", Setter([&](const std::string& v) {
         return parse_double(v, c.max_output_bytes) && c.max_output_bytes >= 1;
       })},
      {"--header-timeout-s", Setter([&](const std::string& v) {
         return parse_double(v, c.header_timeout_s) && c.header_timeout_s >= 0.1 &&
                c.header_timeout_s <= 300;
       })},
      {"--body-timeout-s", Setter([&](const std::string& v) {
         return parse_double(v, c.body_timeout_s) && c.body_timeout_s >= 0.1 &&
                c.body_timeout_s <= 3600;
       })},
      {"--max-connections-per-client", positive_int(c.max_connections_per_client, 1)},
      {"--max-job-seconds", Setter([&](const std::string& v) {
         return parse_double(v, c.max_job_seconds) && c.max_job_seconds >= 0;
       })},
      {"--max-streams", positive_int(c.max_streams, 1)},
      {"--http-threads", positive_int(c.http_threads, 2)},
      {"--retain-days", Setter([&](const std::string& v) {
         return parse_double(v, c.retain_days) && c.retain_days >= 0;
       })},
      {"--max-disk", Setter([&](const std::string& v) { return parse_number(v, c.max_disk); })},
      {"--heartbeat-s", Setter([&](const std::string& v) {
         return parse_double(v, c.heartbeat_s) && c.heartbeat_s >= 0.05 && c.heartbeat_s <= 300;
       })},
      {"--web-dir", Setter([&](const std::string& v) {
         c.web_dir = v;
         return !v.empty();
       })},
      {"--log-level", Setter([&](const std::string& v) {
         c.log_level = v;
         return v == "debug" || v == "info" || v == "warn" || v == "error";
       })},
  };
  add_slurm_options(options, c);
  bool streams_given = false;
  bool data_dir_given = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string key = args[i];
    std::string value;
    bool inline_value = false;
    if (auto eq = key.find('='); key.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
      inline_value = true;
    }
    if (key == "--help" || key == "-h") {
      out.help = true;
      out.message = usage_text();
      return out;
    }
    if (key == "--allow-oversubscribe") {
      c.allow_oversubscribe = true;
      continue;
    }
    auto it = options.find(key);
    if (it == options.end()) return fail("unknown option '" + key + "'\n" + usage_text());
    if (!inline_value) {
      if (i + 1 >= args.size()) return fail("option " + key + " needs a value");
      value = args[++i];
    }
    if (!it->second(value))
      return fail(std::string("invalid value '").append(value).append("' for ").append(key));
    if (key == "--max-streams") streams_given = true;
    if (key == "--data-dir") data_dir_given = true;
  }
  if (auto problem = check_slurm_options(c, data_dir_given, args)) return fail(*problem);
  if (!streams_given) c.max_streams = std::max(1, c.http_threads - 4);
  if (c.max_streams >= c.http_threads) {
    // One pooled thread per connection: streams must leave threads for ordinary requests.
    return fail("--max-streams (" + std::to_string(c.max_streams) +
                ") must be below --http-threads (" + std::to_string(c.http_threads) + ")");
  }
  const unsigned cores = hardware_threads == 0 ? 1 : hardware_threads;
  // With Slurm the simulations run on the cluster's nodes, not on this machine's cores.
  const long demand = c.executor == "slurm" ? 0 : static_cast<long>(c.workers) * c.threads_per_job;
  if (!c.allow_oversubscribe && demand > static_cast<long>(cores)) {
    return fail("--workers x --threads-per-job = " + std::to_string(demand) + " exceeds the " +
                std::to_string(cores) + " cores; pass --allow-oversubscribe to insist");
  }
  if (!c.token_file.empty()) {
    std::ifstream in(c.token_file);
    if (!in) return fail("cannot read --token-file " + c.token_file);
    std::stringstream ss;
    ss << in.rdbuf();
    c.token = trim(ss.str());
    if (c.token.empty()) return fail("--token-file " + c.token_file + " is empty");
  }
  out.config = c;
  return out;
}

}  // namespace shearcell::server
