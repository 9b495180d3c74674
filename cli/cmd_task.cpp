// edgep4 task: change the tasks of a deployed switch without reprogramming it.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.h"
#include "identifier.h"
#include "deploy_state.h"
#include "error.h"
#include "task_change.h"
#include "p4runtime_options.h"
#ifdef EDGEP4_HAVE_P4RUNTIME
#include "p4runtime_deploy.h"
#endif

namespace edgep4::cli {

namespace {
struct TaskArgs {
  std::string target;
  std::string tasks;
  std::string rte;
  std::string state_dir;
  std::string sdk = kDefaultSdk;
  bool dry_run = false;
  std::string name;
  P4RuntimeArgs p4runtime;
};
}  // namespace

void add_task(CLI::App& app, Runner& run) {
  auto args = std::make_shared<TaskArgs>();
  auto* cmd = app.add_subcommand("task", "Apply a changed tasks file to a deployed switch with rule edits only (no reprogramming)");
  cmd->add_option("--target", args->target, "agilio, bmv2 or ebpf")->required()->check(CLI::IsMember({"agilio", "bmv2", "ebpf"}));
  cmd->add_option("--tasks", args->tasks, "the new tasks file (same schema as render/simulate)")->required();
  cmd->add_option("--rte", args->rte,
                  "agilio: RTE HOST:PORT (default 127.0.0.1:20206); bmv2: Thrift HOST:PORT (default 127.0.0.1:9090)");
  cmd->add_option("--name", args->name, "ebpf: the switch's deploy --name (default ebpf)");
  cmd->add_flag("--dry-run", args->dry_run, "print the changes and every command, execute nothing");
  cmd->add_option("--state-dir", args->state_dir, "where deploy recorded the switch (default as for deploy)");
  cmd->add_option("--sdk", args->sdk, "agilio: Netronome SDK directory (rtecli in SDK/p4/bin or SDK/bin)")->capture_default_str();
  add_p4runtime_options(cmd, args->p4runtime);
  set_example(cmd, "edgep4 task --target agilio --tasks examples/tasks-robot.json --rte 10.0.0.12:20206 --dry-run");
  cmd->callback([args, &run] {
    run = [args]() -> int {
      TaskOptions o;
      o.target = parse_target(args->target, "--target");
      o.tasks_file = args->tasks;
      if (o.target == DeployTarget::ebpf) {
        // The switch is this host, known by its deploy --name.
        if (!args->rte.empty()) throw InputError("--rte: not used with --target ebpf (give --name)");
        const std::string name = args->name.empty() ? "ebpf" : args->name;
        require_code_identifier(name, "--name", "--name");
        o.endpoint = Endpoint{name, 0};
      } else {
        if (!args->name.empty()) throw InputError("--name: only for --target ebpf");
        const std::uint16_t default_port = o.target == DeployTarget::agilio ? kRteDefaultPort : kBmv2DefaultThriftPort;
        o.endpoint =
            parse_endpoint(args->rte.empty() ? fmt::format("127.0.0.1:{}", default_port) : args->rte, default_port, "--rte");
      }
      if (auto channel = p4runtime_channel(args->p4runtime, o.target, o.endpoint)) {
        if (!args->rte.empty()) throw InputError("--rte: not with --p4runtime (the switch is named by its P4Runtime address)");
        o.p4runtime = channel;
      }
      o.state_root = args->state_dir.empty() ? default_state_root() : std::filesystem::path(args->state_dir);
      o.sdk = args->sdk;
      o.dry_run = args->dry_run;
      SystemProcessRunner system;
      EchoingProcessRunner echoing(system, std::cout);
      DryRunProcessRunner dry(std::cout);
      ProcessRunner& runner = o.dry_run ? static_cast<ProcessRunner&>(dry) : echoing;
#ifdef EDGEP4_HAVE_P4RUNTIME
      if (o.p4runtime) {
        p4rt::run_task_p4runtime(o, runner, std::cout);
        return 0;
      }
#endif
      run_task(o, runner, std::cout);
      return 0;
    };
  });
}

}  // namespace edgep4::cli
