#include "process_runner.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ostream>
#include <thread>

#include "error.h"

extern char** environ;

namespace edgep4 {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

bool needs_quoting(const std::string& s) {
  if (s.empty()) return true;
  for (char c : s) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       std::strchr("-_./=:,+@%", c) != nullptr;
    if (!plain) return true;
  }
  return false;
}

std::string quote(const std::string& s) {
  if (!needs_quoting(s)) return s;
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

bool is_executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// Pipes are created close-on-exec so a child never inherits another child's ends.
struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() {
    if (::pipe2(fd, O_CLOEXEC) != 0) throw RuntimeError(fmt::format("pipe: {}", std::strerror(errno)));
  }
  ~Pipe() { close_both(); }
  void close_end(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }
  void close_both() {
    close_end(0);
    close_end(1);
  }
};

std::vector<char*> c_argv(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  out.reserve(argv.size() + 1);
  for (const auto& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

// Writing to a child that stopped reading must fail with EPIPE, not kill edgep4; children
// get the default disposition back (see set_child_signals).
void ignore_sigpipe_once() {
  static const bool done = [] {
    ::signal(SIGPIPE, SIG_IGN);
    return true;
  }();
  (void)done;
}

void set_child_signals(posix_spawnattr_t& attr, short flags) {
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, static_cast<short>(flags | POSIX_SPAWN_SETSIGDEF));
}

void record_end(int status, ProcessResult& result) {
  result.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) result.exit_code = 128 + WTERMSIG(status);
  else result.exit_code = 255;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// SIGTERM to the group, SIGKILL after 2 s; returns the child's wait status. The child is
// reaped here and only here: a second waitpid would fail and leave the status at 0.
int stop_group(pid_t pid) {
  ::kill(-pid, SIGTERM);
  for (int i = 0; i < 40; ++i) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(-pid, SIGKILL);
  return wait_for(pid);
}

}  // namespace

std::string format_command(const std::vector<std::string>& argv, const std::string& stdin_label) {
  std::string line = "$";
  for (const auto& a : argv) {
    line += ' ';
    line += quote(a);
  }
  if (!stdin_label.empty()) {
    line += " < ";
    line += quote(stdin_label);
  }
  return line;
}

std::string format_request(const ProcessRequest& request) {
  std::string line = format_command(request.argv, request.stdin_label);
  // Unnamed stdin is shown as a here-document: the transcript stays a runnable script.
  if (request.stdin_label.empty() && request.stdin_data && !request.stdin_data->empty()) {
    line += " <<'EOF'\n" + *request.stdin_data;
    if (line.back() != '\n') line += '\n';
    line += "EOF";
  }
  if (request.cwd.empty()) return line;
  std::string out = "$ cd ";
  out += quote(request.cwd.string());
  out += " &&";
  out += line.substr(1);
  return out;
}

std::optional<fs::path> find_executable(const std::string& name, const std::vector<fs::path>& extra_dirs) {
  if (name.find('/') != std::string::npos) {
    if (is_executable_file(name)) return fs::path(name);
    return std::nullopt;
  }
  for (const auto& dir : extra_dirs)
    if (is_executable_file(dir / name)) return dir / name;
  const char* path = std::getenv("PATH");
  std::string_view rest = path ? path : "/usr/bin:/bin";
  while (true) {
    const auto colon = rest.find(':');
    const fs::path dir = colon == 0 || rest.empty() ? fs::path(".") : fs::path(std::string(rest.substr(0, colon)));
    if (is_executable_file(dir / name)) return dir / name;
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return std::nullopt;
}

ProcessResult SystemProcessRunner::run(const ProcessRequest& request) {
  if (request.argv.empty()) throw RuntimeError("internal: empty command");
  ignore_sigpipe_once();
  ProcessResult result;
  Pipe in, out, err;

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in.fd[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out.fd[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err.fd[1], STDERR_FILENO);
  if (!request.cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, request.cwd.c_str());
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group: a timeout ends the tool and whatever it started.
  set_child_signals(attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);

  auto argv = c_argv(request.argv);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    result.exit_code = 127;
    result.err = fmt::format("cannot start {}: {}", request.argv[0], std::strerror(rc));
    return result;
  }
  in.close_end(0);
  out.close_end(1);
  err.close_end(1);

  const std::string stdin_data = request.stdin_data.value_or("");
  std::size_t written = 0;
  if (stdin_data.empty()) in.close_end(1);
  else ::fcntl(in.fd[1], F_SETFL, O_NONBLOCK);

  const auto deadline = Clock::now() + request.timeout;
  char buffer[65536];
  std::optional<int> status;  // set when the child has been reaped
  while (out.fd[0] >= 0 || err.fd[0] >= 0) {
    const auto now = Clock::now();
    if (now >= deadline) {
      result.timed_out = true;
      status = stop_group(pid);
      break;
    }
    pollfd fds[3];
    int n = 0;
    int out_i = -1, err_i = -1, in_i = -1;
    if (out.fd[0] >= 0) { out_i = n; fds[n++] = {out.fd[0], POLLIN, 0}; }
    if (err.fd[0] >= 0) { err_i = n; fds[n++] = {err.fd[0], POLLIN, 0}; }
    if (in.fd[1] >= 0) { in_i = n; fds[n++] = {in.fd[1], POLLOUT, 0}; }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    const int ready = ::poll(fds, static_cast<nfds_t>(n), static_cast<int>(std::min<long long>(left, 1000)) + 1);
    if (ready < 0) {
      if (errno == EINTR) continue;
      stop_group(pid);
      throw RuntimeError(fmt::format("poll: {}", std::strerror(errno)));
    }
    auto drain = [&](int idx, Pipe& p, std::string& sink) {
      if (idx < 0 || !(fds[idx].revents & (POLLIN | POLLHUP | POLLERR))) return;
      const ssize_t got = ::read(p.fd[0], buffer, sizeof buffer);
      if (got > 0) sink.append(buffer, static_cast<std::size_t>(got));
      else if (got == 0 || errno != EINTR) p.close_end(0);
    };
    drain(out_i, out, result.out);
    drain(err_i, err, result.err);
    if (in_i >= 0 && (fds[in_i].revents & (POLLOUT | POLLERR | POLLHUP))) {
      const ssize_t put = ::write(in.fd[1], stdin_data.data() + written, stdin_data.size() - written);
      if (put > 0) written += static_cast<std::size_t>(put);
      // A child that stops reading (EPIPE) just doesn't get the rest; its exit code says why.
      if (put < 0 && errno != EAGAIN && errno != EINTR) in.close_end(1);
      if (written == stdin_data.size()) in.close_end(1);
    }
  }
  in.close_end(1);
  record_end(status ? *status : wait_for(pid), result);
  return result;
}

BackgroundProcess SystemProcessRunner::start_background(const std::vector<std::string>& argv_in,
                                                        const fs::path& log) {
  if (argv_in.empty()) throw RuntimeError("internal: empty command");
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw RuntimeError(fmt::format("{}: cannot create log file: {}", log.string(), std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  set_child_signals(attr, POSIX_SPAWN_SETSID);  // outlives the terminal and edgep4
  auto argv = c_argv(argv_in);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(log_fd);
  if (rc != 0) throw RuntimeError(fmt::format("cannot start {}: {}", argv_in[0], std::strerror(rc)));
  return BackgroundProcess{pid, log};
}

bool SystemProcessRunner::has_exited(const BackgroundProcess& process) {
  if (process.pid <= 0) return true;
  int status = 0;
  const pid_t r = ::waitpid(process.pid, &status, WNOHANG);
  if (r == process.pid) return true;
  if (r == 0) return false;
  // Not our child (started by an earlier edgep4 run): ask the kernel whether it exists.
  return ::kill(process.pid, 0) != 0 && errno == ESRCH;
}

void SystemProcessRunner::stop_background(const BackgroundProcess& process) {
  if (process.pid <= 0 || has_exited(process)) return;
  ::kill(process.pid, SIGTERM);
  for (int i = 0; i < 40; ++i) {
    if (has_exited(process)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(process.pid, SIGKILL);
  has_exited(process);
}

std::string describe_end(const ProcessResult& result) {
  if (result.signal == 0) return fmt::format("exited with code {}", result.exit_code);
  const char* abbreviation = ::sigabbrev_np(result.signal);
  return abbreviation ? fmt::format("killed by signal {} (SIG{})", result.signal, abbreviation)
                      : fmt::format("killed by signal {}", result.signal);
}

ProcessResult DryRunProcessRunner::run(const ProcessRequest& request) {
  out_ << format_request(request) << "\n";
  return ProcessResult{};
}

BackgroundProcess DryRunProcessRunner::start_background(const std::vector<std::string>& argv,
                                                        const fs::path& log) {
  out_ << format_command(argv) << " >" << quote(log.string()) << " 2>&1 &\n";
  return BackgroundProcess{0, log};
}

void DryRunProcessRunner::stop_background(const BackgroundProcess& process) {
  out_ << "$ kill " << process.pid << "\n";
}

ProcessResult EchoingProcessRunner::run(const ProcessRequest& request) {
  out_ << format_request(request) << "\n" << std::flush;
  return inner_.run(request);
}

BackgroundProcess EchoingProcessRunner::start_background(const std::vector<std::string>& argv,
                                                         const fs::path& log) {
  out_ << format_command(argv) << " >" << quote(log.string()) << " 2>&1 &\n" << std::flush;
  return inner_.start_background(argv, log);
}

void EchoingProcessRunner::stop_background(const BackgroundProcess& process) {
  out_ << "$ kill " << process.pid << "\n" << std::flush;
  inner_.stop_background(process);
}

}  // namespace edgep4
