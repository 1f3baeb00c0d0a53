#include "shearcell/server/slurm_cli.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <sstream>

extern char** environ;

namespace shearcell::server {
namespace {

std::string first_line(const std::string& s) {
  const auto b = s.find_first_not_of(" \n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find('\n', b) - b);
}

}  // namespace

std::string CommandResult::message() const {
  std::string m = first_line(err);
  if (m.empty()) m = first_line(out);
  return m.empty() ? "exit code " + std::to_string(exit_code) : m;
}

CommandResult SlurmCli::run(const std::vector<std::string>& argv, double timeout_s) {
  CommandResult r;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return r;
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  // The daemon blocks SIGTERM/SIGINT for sigwait; the child must not inherit that mask.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    r.err = "cannot run " + argv[0] + " (is Slurm installed and in PATH?)";
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  bool timed_out = false;
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    if (::poll(fds, 2, static_cast<int>(left.count())) < 0 && errno != EINTR) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    r.err = argv[0] + " did not answer within " + std::to_string(static_cast<int>(timeout_s)) +
            " s (is slurmctld up?)";
    return r;
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::optional<std::string> SlurmCli::sbatch(const std::vector<std::string>& args,
                                            std::string& error) {
  std::vector<std::string> argv{"sbatch", "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  const CommandResult r = run(argv);
  if (!r.ok()) {
    error = "sbatch refused the job: " + r.message();
    return std::nullopt;
  }
  // --parsable prints "ID" or "ID;CLUSTER".
  std::string id = first_line(r.out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    error = "sbatch printed no job id: " + r.message();
    return std::nullopt;
  }
  return id;
}

std::map<std::string, SlurmJobState> SlurmCli::parse_squeue(const std::string& text) {
  std::map<std::string, SlurmJobState> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto a = line.find('|');
    if (a == std::string::npos) continue;
    const auto b = line.find('|', a + 1);
    SlurmJobState s;
    s.state = line.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
    if (b != std::string::npos) s.reason = line.substr(b + 1);
    out[line.substr(0, a)] = s;
  }
  return out;
}

std::optional<std::map<std::string, SlurmJobState>> SlurmCli::squeue_mine() {
  // -r: one line per array task; --states=all: also the finished jobs slurmctld keeps.
  const CommandResult r = run({"squeue", "--me", "-h", "-r", "--states=all", "-o", "%i|%T|%r"});
  if (!r.ok()) return std::nullopt;
  return parse_squeue(r.out);
}

std::optional<std::string> SlurmCli::find_by_name(const std::string& name) {
  const CommandResult r =
      run({"squeue", "--me", "-h", "-r", "--states=all", "--name=" + name, "-o", "%i|%T|%r"});
  if (!r.ok()) return std::nullopt;
  const auto jobs = parse_squeue(r.out);
  if (jobs.empty()) return std::nullopt;
  return jobs.begin()->first;
}

CommandResult SlurmCli::scancel(const std::string& job_id) {
  return run({"scancel", job_id});
}

std::optional<std::string> SlurmCli::resolve_partition(const std::string& requested,
                                                       std::string& error) {
  const CommandResult r = run({"sinfo", "-h", "-o", "%P"});
  if (!r.ok()) {
    error = "sinfo failed: " + r.message() + " (is slurmctld reachable? SLURM_CONF?)";
    return std::nullopt;
  }
  std::istringstream in(r.out);
  std::string p, names, default_partition;
  while (std::getline(in, p)) {
    const bool is_default = !p.empty() && p.back() == '*';
    if (is_default) p.pop_back();
    if (is_default) default_partition = p;
    if (!requested.empty() && p == requested) return p;
    names += (names.empty() ? "" : ", ") + p;
  }
  if (requested.empty()) {
    if (!default_partition.empty()) return default_partition;
    error = "the cluster has no default partition; pass --slurm-partition (one of " + names + ")";
  } else {
    error = "--slurm-partition " + requested + " does not exist; partitions: " + names;
  }
  return std::nullopt;
}

bool SlurmCli::is_final(const std::string& state) {
  static const std::set<std::string> pending_or_running{
      "PENDING",   "CONFIGURING",  "RUNNING",      "COMPLETING", "SUSPENDED",
      "REQUEUED",  "REQUEUE_HOLD", "REQUEUE_FED",  "RESIZING",   "SIGNALING",
      "STAGE_OUT", "STOPPED",      "RESV_DEL_HOLD"};
  return !pending_or_running.count(state);
}

}  // namespace shearcell::server
