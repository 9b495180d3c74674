#pragma once
// Input checks of the per-target halves of deploy (deploy_agilio.cpp, deploy_bmv2.cpp), which
// deploy.cpp runs for every switch before any deploy starts.
#include <iosfwd>

#include "deploy.h"

namespace edgep4 {

void check_agilio_inputs(const DeployOptions& options);

void check_bmv2_inputs(const DeployOptions& options);

void check_ebpf_inputs(const DeployOptions& options);
// deploy --target ebpf --unload: the recorded deployment detached and unpinned.
DeployResult unload_ebpf(const DeployOptions& options, std::ostream& log);

// ---- BMv2, shared by the Thrift path (deploy_bmv2.cpp) and the P4Runtime one (lib/p4runtime) ----
struct DeployContext;
// reach: whether a switch answers on the options' endpoint (`channel` "Thrift" or "P4Runtime").
// True when one is to be started (-i, nothing listening); StepFailure naming `option` and `tool`
// when none answers and none is to be started.
bool bmv2_switch_to_start(DeployContext& ctx, const std::string& channel, const std::string& option,
                          const std::string& tool);
// p4c-bm2-ss: ROOT/rendered/main.p4 -> ROOT/main.json and ROOT/main.p4info.txt.
void compile_bmv2_program(DeployContext& ctx, const std::string& p4c, const std::filesystem::path& root);
// Starts `argv` (simple_switch or simple_switch_grpc; its log in the state slot) and waits until
// `listens` accepts connections; StepFailure with the log otherwise (the process stopped).
BackgroundProcess start_bmv2_process(DeployContext& ctx, const std::vector<std::string>& argv, const Endpoint& listens,
                                     const std::string& port_kind);
bool is_local_host(const std::string& host);

// Tool directories inside a Netronome SDK tree, in search order.
std::vector<std::filesystem::path> sdk_tool_dirs(const std::filesystem::path& sdk);

}  // namespace edgep4
