#pragma once
// deploy and task for a BMv2 switch over P4Runtime (simple_switch_grpc; any P4Runtime 1.x
// server that takes BMv2 JSON as its device config): the pipeline is pushed with
// SetForwardingPipelineConfig, the rules written in the strongest atomicity the switch
// accepts, everything read back over the same channel, and a failure restored from the state
// slot (the previous pipeline and rules). No simple_switch_CLI output is parsed on this path.
//
// The state slot is the gRPC address's (STATE/bmv2/<host>_<port>, deploy_state.h); its record
// keeps the device id and the election id, so deploy and task speak as the same controller.
#include <filesystem>
#include <iosfwd>
#include <optional>

#include "deploy.h"
#include "deploy_state.h"
#include "p4runtime_client.h"
#include "p4runtime_entities.h"
#include "task_change.h"

namespace edgep4::p4rt {

// InputError before any switch is touched (the rendered directory, -i, the tools).
void check_p4runtime_deploy_inputs(const DeployOptions& options);
// As deploy_switch, for options.p4runtime set.
DeployResult deploy_switch_p4runtime(const DeployOptions& options, ProcessRunner& runner, std::ostream& log);
// As run_task, for options.p4runtime set.
std::size_t run_task_p4runtime(const TaskOptions& options, ProcessRunner& runner, std::ostream& log);

// The election id asked for, else the one `record` used, else 0:1; the same for the device id
// (else 0).
ElectionId election_id_for(const P4RuntimeChannel& channel, const std::optional<DeploymentRecord>& record);
std::uint64_t device_id_for(const P4RuntimeChannel& channel, const std::optional<DeploymentRecord>& record);
// "0:1" / "7" -> ElectionId; InputError naming `origin` otherwise (0:0 is not an election id).
ElectionId parse_election_id(const std::string& text, const std::string& origin);
std::string format_election_id(const ElectionId& id);

// A BMv2 program as the state slot keeps it: ROOT/main.p4info.txt, ROOT/main.json and the
// rendered ROOT/rendered/runtime.json as entities.
struct SlotProgram {
  P4InfoIndex index;
  std::string device_config;
  std::vector<p4::v1::Entity> entities;
  RuntimeEntities counts;  // how many of each kind
};
SlotProgram load_slot_program(const std::filesystem::path& root);

}  // namespace edgep4::p4rt
