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

// Tool directories inside a Netronome SDK tree, in search order.
std::vector<std::filesystem::path> sdk_tool_dirs(const std::filesystem::path& sdk);

}  // namespace edgep4
