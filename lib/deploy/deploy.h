#pragma once
// `edgep4 deploy`: build a rendered design, load it onto a switch, read the state back and
// compare it with what was meant. A deploy either verifies or leaves the switch running
// what it ran before (see deploy_state.h for where "before" is kept).
#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "error.h"
#include "process_runner.h"
#include "rendered_dir.h"
#include "tcp_probe.h"

namespace edgep4 {

inline constexpr std::uint16_t kRteDefaultPort = 20206;
inline constexpr std::uint16_t kBmv2DefaultThriftPort = 9090;
inline constexpr const char* kDefaultSdk = "/opt/netronome";
inline constexpr const char* kDefaultPlatform = "lithium";

inline constexpr std::uint16_t kP4RuntimeDefaultPort = 9559;

// bmv2 over P4Runtime (deploy/task --p4runtime; lib/p4runtime): the options' `endpoint` is
// then the gRPC server, which also names the state slot.
struct P4RuntimeChannel {
  std::optional<std::uint64_t> device_id;  // unset: the one the state slot recorded, else 0
  // HIGH:LOW; unset: the one the state slot recorded, else 0:1.
  std::optional<std::pair<std::uint64_t, std::uint64_t>> election_id;
  std::uint16_t thrift_port = kBmv2DefaultThriftPort;  // of a simple_switch_grpc started with -i
};

struct DeployOptions {
  DeployTarget target = DeployTarget::agilio;
  std::filesystem::path rendered_dir;
  Endpoint endpoint;                 // RTE (agilio) or Thrift server (bmv2)
  std::string switch_name = "switch";
  std::filesystem::path state_root;  // see deploy_state.h
  bool dry_run = false;

  // Agilio
  std::string platform = kDefaultPlatform;
  std::filesystem::path sdk = kDefaultSdk;
  std::vector<std::string> build_flags;  // appended to nfp4build verbatim
  // Build and design-load even when main.p4, plugin.c and the build options are those of the
  // running design (otherwise only the configuration is reloaded).
  bool full_reload = false;

  // BMv2
  std::vector<std::string> interfaces;   // "0@veth0": start simple_switch with these (ebpf: attach to them)
  std::vector<std::string> p4c_flags;    // appended to p4c-bm2-ss verbatim
  std::optional<P4RuntimeChannel> p4runtime;

  // eBPF: -i PORT@IFACE (interfaces above) are the switch ports; maps and program are pinned
  // under bpf_pin_root/<switch name>/<deployment>.
  std::filesystem::path bpf_pin_root = "/sys/fs/bpf/edgep4";
  std::string clang = "clang";
  bool unload = false;  // ebpf: detach from the interfaces, unpin, forget the deployment

  std::chrono::milliseconds connect_timeout{std::chrono::seconds(3)};
  std::chrono::milliseconds ready_timeout{std::chrono::seconds(15)};
  std::chrono::milliseconds build_timeout{std::chrono::minutes(30)};
  std::chrono::milliseconds load_timeout{std::chrono::minutes(5)};
  std::chrono::milliseconds query_timeout{std::chrono::minutes(1)};
};

// An external command that failed: which step, what ran, how it ended.
class StepFailure : public RuntimeError {
 public:
  StepFailure(std::string step, const std::vector<std::string>& argv, const ProcessResult& result,
              std::chrono::milliseconds timeout);
  StepFailure(std::string step, std::string message);  // a failure that is not a command's exit
  const std::string& step() const { return step_; }

 private:
  std::string step_;
};

struct DeployResult {
  bool ok = false;
  std::string summary;  // one line: what is on the switch now
};

// Checks everything that can be checked without touching a switch (files, manifests,
// tools); InputError on the first problem. Called for every switch before any deploy runs.
void check_deploy_inputs(const DeployOptions& options);

// Runs one deploy, transcript to `log`. Returns ok with a summary, or throws StepFailure /
// RuntimeError whose message includes what the rollback did.
DeployResult deploy_switch(const DeployOptions& options, ProcessRunner& runner, std::ostream& log);

// ---- shared by the target implementations and `task` ----

// Runs one command as part of `step`; throws StepFailure unless it exits 0.
ProcessResult run_step(ProcessRunner& runner, const std::string& step, ProcessRequest request);

// "1 rule", "3 rules": report wording.
std::string count_of(std::size_t n, const std::string& noun);

// Resolved tool path, or the bare name in a dry run when it is missing (with a note to `log`).
std::string resolve_tool(const std::string& name, const std::vector<std::filesystem::path>& dirs, bool dry_run,
                         std::ostream& log, const std::string& how_to_fix);

}  // namespace edgep4
