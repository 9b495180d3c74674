#pragma once
// `edgep4 task`: change what a deployed switch does without reprogramming it — rebind a
// TID, change a tremor threshold, replace the pose table. The new tasks file is rendered
// with the same library `edgep4 render` uses; when the program itself would differ
// (a task kind that was not compiled in, another FSR count or UDP port) the change is an
// input error and nothing runs. Otherwise the minimal rule changes between the recorded
// deployment and the new configuration are applied, verified by read-back, and undone
// on failure.
#include <filesystem>
#include <iosfwd>
#include <string_view>
#include <vector>

#include "deploy.h"

namespace edgep4 {

struct TaskOptions {
  DeployTarget target = DeployTarget::agilio;
  std::filesystem::path tasks_file;
  Endpoint endpoint;
  std::filesystem::path state_root;
  std::filesystem::path sdk = kDefaultSdk;  // agilio: where rtecli is
  std::optional<P4RuntimeChannel> p4runtime;  // bmv2: `endpoint` is the gRPC server
  bool dry_run = false;
  std::chrono::milliseconds connect_timeout{std::chrono::seconds(3)};
  std::chrono::milliseconds query_timeout{std::chrono::minutes(1)};
};

// Returns the number of changes applied (0: already up to date). InputError before
// anything runs; RuntimeError (with what the rollback did) after.
std::size_t run_task(const TaskOptions& options, ProcessRunner& runner, std::ostream& log);

// ---- the steps every control channel shares (the P4Runtime one lives in lib/p4runtime) ----
struct DeploymentRecord;
class SwitchState;
struct RenderedProgram;
// The tasks file rendered for the target.
RenderedProgram render_task_program(const TaskOptions& options);
// The recorded deployment of the switch; InputError saying how to deploy one when there is none.
DeploymentRecord recorded_deployment(const TaskOptions& options, const SwitchState& state);
// InputError unless `next` needs the data-plane program that runs (rules cannot change it).
void check_same_program(const TaskOptions& options, const RenderedProgram& next,
                        const std::filesystem::path& deployed_rendered);
// The plan's header and one line per change; false when there is nothing to do.
bool announce_task_plan(const TaskOptions& options, std::ostream& log, const DeploymentRecord& record,
                        std::string_view control_channel, const std::vector<std::string>& changes);
// After the changes verified: the new configuration becomes the recorded one.
std::size_t finish_task(const TaskOptions& options, ProcessRunner& runner, std::ostream& log, SwitchState& state,
                        const DeploymentRecord& record, const RenderedProgram& next, std::size_t changes,
                        std::string_view control_channel);

}  // namespace edgep4
