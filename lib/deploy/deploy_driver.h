#pragma once
// Deploy as data: a target is a list of steps (reach, build, load) plus how to read the
// switch back, summarise and roll back; one driver runs the list for every target, narrates
// it, verifies, records the deployment and rolls back on failure. A step's actions carry
// their own dry-run wording (DeployContext::act), so no step branches on --dry-run.
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "deploy.h"
#include "deploy_state.h"

namespace edgep4 {

struct DeployContext {
  const DeployOptions& options;
  ProcessRunner& runner;
  std::ostream& log;
  SwitchState& state;
  const std::optional<DeploymentRecord>& previous;

  bool dry_run() const { return !runner.executes(); }
  // Does `action`; in a dry run writes "# would <would>" instead. Commands go through the
  // runner, which prints them in a dry run, so they need no wording of their own.
  void act(const std::string& would, const std::function<void()>& action) const;
  // A line only a dry run prints ("# ..."): what a real run decides from the switch's answers.
  void dry_note(const std::string& text) const;
};

struct DeployStep {
  std::string name;             // "reach", "build", "load": the narration's "-- name" and a failure's step
  bool changes_switch = false;  // a failure in this step or later is rolled back
  std::function<void(DeployContext&)> run;
};

// What a target knows and the driver does not.
class TargetDeployment {
 public:
  virtual ~TargetDeployment() = default;
  virtual std::string target_name() const = 0;   // "bmv2"
  virtual std::string endpoint_label() const = 0; // "Thrift 127.0.0.1:9090", "RTE host:port"
  virtual const RenderedDir& rendered() const = 0;
  virtual std::vector<DeployStep> steps() = 0;
  // Dry run: what a failure after the switch was changed would undo (after the last step
  // before the first switch-changing one has run).
  virtual std::string rollback_promise(const DeployContext& ctx) const = 0;
  // Differences between the rendered design and the switch's read-back (none in a dry run).
  virtual std::vector<std::string> read_back(DeployContext& ctx) = 0;
  virtual std::string config_file() const = 0;      // what read_back compares against
  virtual std::string who_reports() const = 0;      // "the switch on 127.0.0.1:9090", "RTE host:port"
  virtual std::string verified_summary() const = 0; // "106 rules, ..."
  virtual void complete_record(DeploymentRecord& record) const = 0;
  virtual std::string ok_line(const DeployContext& ctx, const std::string& summary) const = 0;
  // Puts the switch back to what ran before; the sentence that tells the user what happened.
  virtual std::string roll_back(DeployContext& ctx) = 0;
};

// Checks the inputs and finds the tools (a missing one is a note in a dry run, on `log`).
std::unique_ptr<TargetDeployment> make_agilio_deployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log);
std::unique_ptr<TargetDeployment> make_bmv2_deployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log);
std::unique_ptr<TargetDeployment> make_ebpf_deployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log);

DeployResult run_deployment(TargetDeployment& target, DeployContext& ctx);

// The first thing a real deploy changes: the lock is taken and the rendered design copied
// into the pending slot (all a dry run says is where it would go).
void stage_rendered(DeployContext& ctx, const RenderedDir& rendered, const std::filesystem::path& into);

}  // namespace edgep4
