#pragma once
// --p4runtime HOST:PORT, --device-id, --election-id: shared by deploy and task, which hand a
// bmv2 switch to lib/p4runtime when --p4runtime is given.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "deploy.h"

namespace edgep4::cli {

struct P4RuntimeArgs {
  std::string address;
  std::uint64_t device_id = 0;
  std::string election_id;
  CLI::Option* device_option = nullptr;
  CLI::Option* election_option = nullptr;
};

void add_p4runtime_options(CLI::App* cmd, P4RuntimeArgs& args);

// nullopt without --p4runtime (InputError if --device-id or --election-id is given without it).
// Otherwise the channel, with `endpoint` set to the gRPC server; InputError for another target,
// or when this edgep4 was built without the P4Runtime client.
std::optional<P4RuntimeChannel> p4runtime_channel(const P4RuntimeArgs& args, DeployTarget target, Endpoint& endpoint);

}  // namespace edgep4::cli
