#include "p4runtime_options.h"

#include <fmt/format.h>

#include "error.h"
#include "option_checks.h"
#ifdef EDGEP4_HAVE_P4RUNTIME
#include "p4runtime_deploy.h"
#endif

namespace edgep4::cli {

void add_p4runtime_options(CLI::App* cmd, P4RuntimeArgs& args) {
  cmd->add_option("--p4runtime", args.address,
                  "bmv2: the switch's P4Runtime server HOST:PORT (simple_switch_grpc, e.g. 127.0.0.1:9559) in place of "
                  "Thrift and simple_switch_CLI");
  args.device_option = cmd->add_option("--device-id", args.device_id,
                                       "bmv2 --p4runtime: the P4Runtime device id (default: the one the state slot "
                                       "recorded, else 0)")
                           ->check(unsigned_integer());
  args.election_option = cmd->add_option(
      "--election-id", args.election_id,
      "bmv2 --p4runtime: election id N or HIGH:LOW (default: the one the state slot recorded, else 1)");
}

std::optional<P4RuntimeChannel> p4runtime_channel(const P4RuntimeArgs& args, DeployTarget target, Endpoint& endpoint) {
  if (args.address.empty()) {
    if (args.election_option && args.election_option->count() > 0) throw InputError("--election-id: only with --p4runtime");
    if (args.device_option && args.device_option->count() > 0) throw InputError("--device-id: only with --p4runtime");
    return std::nullopt;
  }
  if (target != DeployTarget::bmv2) throw InputError("--p4runtime: only for --target bmv2");
#ifdef EDGEP4_HAVE_P4RUNTIME
  P4RuntimeChannel channel;
  if (args.device_option && args.device_option->count() > 0) channel.device_id = args.device_id;
  if (!args.election_id.empty()) {
    const auto id = p4rt::parse_election_id(args.election_id, "--election-id");
    channel.election_id = std::make_pair(id.high, id.low);
  }
  endpoint = parse_endpoint(args.address, kP4RuntimeDefaultPort, "--p4runtime");
  return channel;
#else
  (void)endpoint;
  throw InputError(
      "--p4runtime: this edgep4 was built without the P4Runtime client (CMake found no gRPC, protobuf or P4Runtime "
      "protos: see its 'P4Runtime client' message; scripts/install-deps installs them); use --rte for Thrift");
#endif
}

}  // namespace edgep4::cli
