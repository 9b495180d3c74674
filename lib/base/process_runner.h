#pragma once
// The one seam between EdgeP4 and external tools (nfp4build, rtecli, p4c-bm2-ss,
// simple_switch, simple_switch_CLI). Deploy code never calls fork/exec itself: it hands a
// ProcessRequest to a ProcessRunner, so a dry run prints the same commands a real run
// would execute, in the same order, and tests can swap the tools on PATH.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace edgep4 {

struct ProcessRequest {
  std::vector<std::string> argv;          // argv[0] is a path or a name looked up on PATH
  std::optional<std::string> stdin_data;  // fed to the child's stdin, then closed
  std::string stdin_label;                // how a transcript shows stdin ("< commands.txt"); empty: a here-doc
  std::filesystem::path cwd;              // empty: edgep4's working directory
  std::chrono::milliseconds timeout{std::chrono::minutes(10)};
};

struct ProcessResult {
  int exit_code = 0;      // 128+N when killed by signal N; 127 when it could not start
  int signal = 0;         // the signal that killed it, 0 when it exited
  std::string out;        // captured stdout
  std::string err;        // captured stderr
  bool timed_out = false;  // it was still running at the timeout and was stopped
  bool ok() const { return exit_code == 0 && !timed_out; }
};

// "exited with code 3", "killed by signal 15 (SIGTERM)".
std::string describe_end(const ProcessResult& result);

// A process left running after edgep4 exits (simple_switch). pid 0 in a dry run.
struct BackgroundProcess {
  pid_t pid = 0;
  std::filesystem::path log;  // where its stdout and stderr go
};

class ProcessRunner {
 public:
  virtual ~ProcessRunner() = default;
  virtual ProcessResult run(const ProcessRequest& request) = 0;
  // Starts a daemon in its own session with output to `log`; it outlives this process.
  virtual BackgroundProcess start_background(const std::vector<std::string>& argv,
                                             const std::filesystem::path& log) = 0;
  // True when the process has exited (it is reaped if it was our child).
  virtual bool has_exited(const BackgroundProcess& process) = 0;
  // Ends a background process this runner started (by pid, SIGTERM then SIGKILL).
  virtual void stop_background(const BackgroundProcess& process) = 0;
  // False for the dry-run runner: results carry no tool output to interpret.
  virtual bool executes() const = 0;
};

// Runs commands for real: posix_spawn, stdout/stderr captured through pipes, a timeout
// after which the whole process group is sent SIGTERM, and SIGKILL 2 s later.
class SystemProcessRunner : public ProcessRunner {
 public:
  ProcessResult run(const ProcessRequest& request) override;
  BackgroundProcess start_background(const std::vector<std::string>& argv,
                                     const std::filesystem::path& log) override;
  bool has_exited(const BackgroundProcess& process) override;
  void stop_background(const BackgroundProcess& process) override;
  bool executes() const override { return true; }
};

// Executes nothing: prints each command ("$ argv...") to `out` and reports success.
class DryRunProcessRunner : public ProcessRunner {
 public:
  explicit DryRunProcessRunner(std::ostream& out) : out_(out) {}
  ProcessResult run(const ProcessRequest& request) override;
  BackgroundProcess start_background(const std::vector<std::string>& argv,
                                     const std::filesystem::path& log) override;
  bool has_exited(const BackgroundProcess&) override { return false; }
  void stop_background(const BackgroundProcess& process) override;
  bool executes() const override { return false; }

 private:
  std::ostream& out_;
};

// Prints each command before handing it to `inner`, so a real run leaves a transcript
// with exactly the lines a dry run shows.
class EchoingProcessRunner : public ProcessRunner {
 public:
  EchoingProcessRunner(ProcessRunner& inner, std::ostream& out) : inner_(inner), out_(out) {}
  ProcessResult run(const ProcessRequest& request) override;
  BackgroundProcess start_background(const std::vector<std::string>& argv,
                                     const std::filesystem::path& log) override;
  bool has_exited(const BackgroundProcess& process) override { return inner_.has_exited(process); }
  void stop_background(const BackgroundProcess& process) override;
  bool executes() const override { return inner_.executes(); }

 private:
  ProcessRunner& inner_;
  std::ostream& out_;
};

// "$ a b 'c d' < commands.txt": shell-quoted only where needed, for transcripts and errors.
std::string format_command(const std::vector<std::string>& argv, const std::string& stdin_label = "");
// format_command plus "cd DIR && " when the request has a working directory.
std::string format_request(const ProcessRequest& request);

// First executable `name` in `extra_dirs` (in order) and then on PATH; nullopt if none.
// A name containing '/' is taken as a path.
std::optional<std::filesystem::path> find_executable(const std::string& name,
                                                     const std::vector<std::filesystem::path>& extra_dirs = {});

}  // namespace edgep4
