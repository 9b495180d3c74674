// task --target bmv2 --p4runtime: the rule changes between the recorded deployment and the new
// tasks file, as P4Runtime updates, checked against a Read before and after, restored from a
// Read on failure.
#include <fmt/format.h>

#include <ostream>

#include "deploy_state.h"
#include "json_input.h"
#include "p4runtime_changes.h"
#include "p4runtime_deploy.h"
#include "render.h"

namespace edgep4::p4rt {
namespace fs = std::filesystem;

std::size_t run_task_p4runtime(const TaskOptions& o, ProcessRunner& runner, std::ostream& log) {
  const auto next = render_task_program(o);
  SwitchState state(o.state_root, DeployTarget::bmv2, o.endpoint);
  const DeploymentRecord record = recorded_deployment(o, state);
  if (!record.p4runtime.is_object())
    throw InputError(fmt::format("the bmv2 switch recorded at {} was deployed over Thrift: change it with task --rte, "
                                 "or deploy it with --p4runtime first",
                                 o.endpoint.str()));
  check_same_program(o, next, state.current_dir() / "rendered");
  const SlotProgram deployed = load_slot_program(state.current_dir());
  const auto runtime = next.files.find("runtime.json");
  if (runtime == next.files.end()) throw RuntimeError("internal: render produced no runtime.json");
  const std::string origin = o.tasks_file.string() + " (rendered runtime.json)";
  const auto wanted = entities_of(entities_from_runtime_json(JsonDocument::parse(runtime->second, origin).raw(),
                                                             deployed.index, origin));
  const auto plan = plan_changes(deployed.entities, wanted, deployed.index);
  if (!announce_task_plan(o, log, record, "P4Runtime", plan.descriptions())) return 0;

  const P4RuntimeChannel channel = o.p4runtime.value_or(P4RuntimeChannel{});
  const std::uint64_t device = device_id_for(channel, record);
  const ElectionId election = election_id_for(channel, record);
  const auto filters = filters_for(deployed.entities, wanted);
  log << "-- reach\n";
  if (!runner.executes()) {
    log << fmt::format("# would become the primary controller of device {} on P4Runtime {} (election id {}), read "
                       "the switch and compare it with the recorded deployment\n"
                       "# would write {} deletes, {} modifies, {} inserts (one batch each, the strongest atomicity "
                       "the switch accepts), read back, and restore the recorded rules on a failure\n",
                       device, o.endpoint.str(), format_election_id(election), plan.deletes.size(),
                       plan.modifies.size(), plan.inserts.size());
    log << "-- dry run complete: nothing was executed\n";
    return plan.size();
  }
  if (auto why = tcp_connect_error(o.endpoint, o.connect_timeout))
    throw StepFailure("reach", fmt::format("no P4Runtime server answers on {}: {}. Nothing was changed.", o.endpoint.str(),
                                           *why));
  state.begin();
  std::unique_ptr<Client> client;
  try {
    client = std::make_unique<Client>(o.endpoint.str(), device, election, std::max(o.connect_timeout, std::chrono::milliseconds(5000)));
    // The switch must still hold what was recorded, or the plan would be against fiction.
    const auto drift = differences(deployed.entities, client->read(filters), deployed.index);
    if (!drift.empty())
      throw StepFailure("reach", fmt::format("the switch no longer matches the recorded deployment ({}):\n  {}\nRedeploy "
                                             "with edgep4 deploy. Nothing was changed.",
                                             (state.current_dir() / "rendered" / "runtime.json").string(),
                                             fmt::join(drift, "\n  ")));
  } catch (const StepFailure&) {
    state.discard();
    throw;
  } catch (const std::exception& e) {
    state.discard();
    throw StepFailure("reach", std::string(e.what()) + ". Nothing was changed.");
  }

  BatchWriter writer(*client);
  std::string failure;
  std::string step = "apply";
  try {
    log << "-- apply\n";
    writer.apply(plan);
    log << fmt::format("# {} written ({})\n", count_of(plan.size(), "update"), atomicity_name(writer.mode()));
    log << "-- verify\n";
    step = "verify";
    const auto diffs = differences(wanted, client->read(filters), deployed.index);
    if (!diffs.empty())
      failure = fmt::format("step 'verify' failed: {} difference{} after the changes:\n  {}", diffs.size(),
                            diffs.size() == 1 ? "" : "s", fmt::join(diffs, "\n  "));
  } catch (const std::exception& e) {
    failure = fmt::format("step '{}' failed: {}", step, e.what());
  }
  if (!failure.empty()) {
    log << "-- rollback\n";
    try {
      const auto left = restore(*client, filters, deployed.entities, deployed.index);
      failure += left.empty() ? "\nrolled back: the switch holds the recorded configuration again (read back)"
                              : fmt::format("\nROLLBACK INCOMPLETE:\n  {}\nredeploy with edgep4 deploy",
                                            fmt::join(left, "\n  "));
    } catch (const std::exception& r) {
      failure += fmt::format("\nROLLBACK FAILED, the switch state is unknown: {}\nredeploy with edgep4 deploy", r.what());
    }
    state.discard();
    throw RuntimeError(failure);
  }
  DeploymentRecord updated = record;
  updated.p4runtime["election_id"] = format_election_id(election);
  updated.p4runtime["device_id"] = device;
  updated.p4runtime["atomicity"] = atomicity_name(writer.mode());
  return finish_task(o, runner, log, state, updated, next, plan.size(), "P4Runtime");
}

}  // namespace edgep4::p4rt
