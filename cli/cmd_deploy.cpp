// edgep4 deploy: build, load and verify a rendered design on one switch or an inventory.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.h"
#include "option_checks.h"
#include "deploy.h"
#include "deploy_state.h"
#include "error.h"
#include "identifier.h"
#include "inventory.h"
#include "p4runtime_options.h"
#ifdef EDGEP4_HAVE_P4RUNTIME
#include "p4runtime_deploy.h"
#endif

namespace edgep4::cli {

namespace {
struct DeployArgs {
  std::string target;
  std::string dir;
  std::string rte;
  std::string inventory;
  std::string state_dir;
  std::string name;
  bool dry_run = false;
  bool full_reload = false;
  std::string platform = kDefaultPlatform;
  std::string sdk = kDefaultSdk;
  std::vector<std::string> build_flags;
  std::vector<std::string> interfaces;
  std::vector<std::string> p4c_flags;
  bool unload = false;
  std::string pin_root = "/sys/fs/bpf/edgep4";
  std::string clang = "clang";
  double ready_timeout_s = 15;
  double connect_timeout_s = 3;
  P4RuntimeArgs p4runtime;
};

std::chrono::milliseconds seconds(double s, const std::string& option) {
  if (!(s > 0) || s > 86400) throw InputError(fmt::format("{} = {}: expected seconds in (0, 86400]", option, s));
  return std::chrono::milliseconds(static_cast<long long>(s * 1000));
}
}  // namespace

void add_deploy(CLI::App& app, Runner& run) {
  auto args = std::make_shared<DeployArgs>();
  auto* cmd = app.add_subcommand("deploy", "Build a rendered design, load it onto a switch and verify it (transactional)");
  cmd->add_option("--target", args->target, "agilio, bmv2 or ebpf")->required()->check(CLI::IsMember({"agilio", "bmv2", "ebpf"}));
  auto* dir = cmd->add_option("--dir", args->dir, "rendered directory (edgep4 render -o); this or --inventory");
  auto* rte = cmd->add_option("--rte", args->rte,
                              "agilio: RTE HOST:PORT (default 127.0.0.1:20206); bmv2: Thrift HOST:PORT (default 127.0.0.1:9090; with "
                              "--p4runtime and -i: the Thrift port the started switch opens)");
  auto* inv = cmd->add_option("--inventory", args->inventory, "JSON file: switches [{name, target, rte, dir}], deployed in order");
  dir->excludes(inv);
  rte->excludes(inv);
  cmd->add_flag("--dry-run", args->dry_run, "print every command in order, execute nothing");
  cmd->add_option("--state-dir", args->state_dir,
                  "where deployed designs are kept for rollback (default $XDG_STATE_HOME/edgep4 or ~/.local/state/edgep4)");
  cmd->add_option("--name", args->name, "switch name in reports (default: the address)");
  cmd->add_option("--platform", args->platform, "agilio: nfp4build -l platform (lithium, hydrogen, beryllium, carbon, ...)")
      ->capture_default_str();
  cmd->add_option("--sdk", args->sdk, "agilio: Netronome SDK directory (tools in SDK/p4/bin or SDK/bin)")->capture_default_str();
  cmd->add_option("--build-flag", args->build_flags, "agilio: extra nfp4build argument, repeatable (--build-flag=-DPIF_PLUGIN_INIT)");
  cmd->add_flag("--full-reload", args->full_reload,
                "agilio: build and design-load even when only user_config.json changed (default: config-reload)");
  cmd->add_option("-i,--interface", args->interfaces,
                  "bmv2: start simple_switch with PORT@IFACE, repeatable (else attach to a running one); ebpf: the "
                  "switch ports, PORT@IFACE for each");
  cmd->add_flag("--unload", args->unload, "ebpf: detach the recorded program from its interfaces and unpin it");
  cmd->add_option("--pin-root", args->pin_root, "ebpf: bpffs directory for the pinned maps and program")->capture_default_str();
  cmd->add_option("--clang", args->clang, "ebpf: the compiler for the BPF target (e.g. clang-16)")->capture_default_str();
  cmd->add_option("--p4c-flag", args->p4c_flags, "bmv2: extra p4c-bm2-ss argument, repeatable");
  cmd->add_option("--ready-timeout", args->ready_timeout_s, "bmv2: seconds to wait for the Thrift port")
      ->check(number_in(0.001, 86400, "0.001 .. 86400"))
      ->capture_default_str();
  cmd->add_option("--connect-timeout", args->connect_timeout_s, "seconds for the reachability check")
      ->check(number_in(0.001, 86400, "0.001 .. 86400"))
      ->capture_default_str();
  add_p4runtime_options(cmd, args->p4runtime);
  set_example(cmd, "edgep4 deploy --target agilio --dir rendered-robot --rte 10.0.0.12:20206 --dry-run");

  cmd->callback([args, &run] {
    run = [args]() -> int {
      if (args->dir.empty() && args->inventory.empty() && !args->unload)
        throw InputError("deploy: give --dir RENDERED_DIR or --inventory FILE");
      DeployOptions o;
      o.target = parse_target(args->target, "--target");
      o.dry_run = args->dry_run;
      o.state_root = args->state_dir.empty() ? default_state_root() : std::filesystem::path(args->state_dir);
      o.platform = args->platform;
      o.sdk = args->sdk;
      o.build_flags = args->build_flags;
      o.full_reload = args->full_reload;
      o.interfaces = args->interfaces;
      o.p4c_flags = args->p4c_flags;
      o.unload = args->unload;
      o.clang = args->clang;
      // Recorded in the deployment: absolute, so `task` and unload find the pins from anywhere.
      o.bpf_pin_root = std::filesystem::absolute(args->pin_root).lexically_normal();
      if (o.unload && o.target != DeployTarget::ebpf) throw InputError("--unload: only for --target ebpf");
      if (o.target == DeployTarget::ebpf && !args->inventory.empty())
        throw InputError("--inventory: not for --target ebpf (an eBPF switch is this host; deploy on each host)");
      o.ready_timeout = seconds(args->ready_timeout_s, "--ready-timeout");
      o.connect_timeout = seconds(args->connect_timeout_s, "--connect-timeout");

      SystemProcessRunner system;
      EchoingProcessRunner echoing(system, std::cout);
      DryRunProcessRunner dry(std::cout);
      ProcessRunner& runner = o.dry_run ? static_cast<ProcessRunner&>(dry) : echoing;

      Endpoint p4runtime_endpoint;
      auto channel = p4runtime_channel(args->p4runtime, o.target, p4runtime_endpoint);
      if (channel && !args->inventory.empty()) throw InputError("--p4runtime: not with --inventory (deploy each switch)");
      if (!args->inventory.empty()) {
        const auto switches = load_inventory(args->inventory, o.target);
        const auto outcomes = deploy_inventory(switches, o, runner, std::cout, std::cerr);
        std::size_t failed = 0;
        for (const auto& x : outcomes) failed += x.ok ? 0 : 1;
        if (failed == outcomes.size())
          throw RuntimeError(fmt::format("all {} switches failed (see above)", failed));
        if (failed > 0)
          throw RuntimeError(fmt::format("{} of {} switches failed (see above); the others are deployed and verified",
                                         failed, outcomes.size()));
        return 0;
      }
      if (o.target == DeployTarget::ebpf) {
        // The switch is this host: it is known by its name (state slot and pin directory).
        if (!args->rte.empty()) throw InputError("--rte: not used with --target ebpf (the switch is this host)");
        o.switch_name = args->name.empty() ? "ebpf" : args->name;
        require_code_identifier(o.switch_name, "--name", "--name");
        o.endpoint = Endpoint{o.switch_name, 0};
        if (!o.unload) {
          if (args->dir.empty()) throw InputError("deploy --target ebpf: give --dir RENDERED_DIR");
          o.rendered_dir = args->dir;
        }
        check_deploy_inputs(o);
        deploy_switch(o, runner, std::cout);
        return 0;
      }
      if (channel) {
        o.endpoint = p4runtime_endpoint;
        // --rte is then the Thrift port a simple_switch_grpc started with -i also opens.
        if (!args->rte.empty()) {
          if (args->interfaces.empty())
            throw InputError("--rte with --p4runtime: only sets the Thrift port of a simple_switch_grpc started with -i");
          channel->thrift_port = parse_endpoint(args->rte, kBmv2DefaultThriftPort, "--rte").port;
        }
        o.p4runtime = channel;
        o.rendered_dir = args->dir;
        o.switch_name = args->name.empty() ? o.endpoint.str() : args->name;
#ifdef EDGEP4_HAVE_P4RUNTIME
        p4rt::check_p4runtime_deploy_inputs(o);
        p4rt::deploy_switch_p4runtime(o, runner, std::cout);
#endif
        return 0;
      }
      const std::uint16_t default_port = o.target == DeployTarget::agilio ? kRteDefaultPort : kBmv2DefaultThriftPort;
      o.endpoint = parse_endpoint(args->rte.empty() ? fmt::format("127.0.0.1:{}", default_port) : args->rte, default_port, "--rte");
      o.rendered_dir = args->dir;
      o.switch_name = args->name.empty() ? o.endpoint.str() : args->name;
      check_deploy_inputs(o);
      deploy_switch(o, runner, std::cout);
      return 0;
    };
  });
}

}  // namespace edgep4::cli
