#include "task_change.h"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <string_view>

#include "bmv2_cli.h"
#include "ebpf_task_plan.h"
#include "deploy_state.h"
#include "deploy_targets.h"
#include "json_input.h"
#include "json_rows.h"
#include "output_file.h"
#include "render.h"
#include "rte_client.h"
#include "rte_design.h"
#include "task_change_plan.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

// "line 12: deployed '...', new '...'" for the first line where two sources differ.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (std::size_t n = 1;; ++n) {
    const bool ga = static_cast<bool>(std::getline(ia, la));
    const bool gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "they differ only in line endings";
    if (!ga || !gb || la != lb)
      return fmt::format("line {}: deployed '{}', new '{}'", n, ga ? la : "(end of file)", gb ? lb : "(end of file)");
  }
}

}  // namespace

RenderedProgram render_task_program(const TaskOptions& o) {
  RenderRequest req;
  req.tasks_file = o.tasks_file;
  req.target = o.target == DeployTarget::agilio ? RenderTarget::agilio
               : o.target == DeployTarget::bmv2   ? RenderTarget::bmv2
                                                  : RenderTarget::ebpf;
  return render_program(req);
}

namespace {
const std::string& file_of(const RenderedProgram& p, const std::string& name) {
  auto it = p.files.find(name);
  if (it == p.files.end()) throw RuntimeError(fmt::format("internal: render produced no {}", name));
  return it->second;
}

}  // namespace

// The data-plane program must be the one running: otherwise rules cannot express the change.
void check_same_program(const TaskOptions& o, const RenderedProgram& next, const fs::path& deployed_rendered) {
  std::vector<std::string> sources = {"main.p4"};
  if (o.target == DeployTarget::agilio) sources.push_back("plugin.c");
  if (o.target == DeployTarget::ebpf) sources = {std::string(ebpf::kProgramFile)};
  for (const auto& name : sources) {
    const std::string deployed = read_text_file(deployed_rendered / name);
    const std::string& wanted = file_of(next, name);
    if (deployed != wanted)
      throw InputError(fmt::format("{}: this configuration needs a different {} than the one running on {} ({}); rules "
                                   "cannot express it — run edgep4 render and edgep4 deploy instead. Nothing was changed.",
                                   o.tasks_file.string(), name, o.endpoint.str(), first_difference(deployed, wanted)));
  }
}

namespace {

void write_new_rendered(SwitchState& state, const RenderedProgram& next) {
  copy_tree(state.current_dir(), state.pending());
  for (const auto& [name, content] : next.files) {
    write_output_file(state.pending() / "rendered" / name, content);
  }
}

DeploymentRecord updated_record(DeploymentRecord record, const TaskOptions& o, const RenderedProgram& next) {
  record.source_dir = fmt::format("task {}", fs::absolute(o.tasks_file).lexically_normal().string());
  record.deployed_at = utc_timestamp_now();
  record.edgep4_version = EDGEP4_VERSION;
  try {
    record.manifest = nlohmann::json::parse(file_of(next, "manifest.json"));
  } catch (const std::exception&) {
  }
  return record;
}

}  // namespace

// Prints the plan's header and one line per change; false when there is nothing to do.
bool announce_task_plan(const TaskOptions& o, std::ostream& log, const DeploymentRecord& record,
                        std::string_view control_channel, const std::vector<std::string>& changes) {
  log << fmt::format("== task {} on {} switch '{}' ({} {}): {} change{}{}\n", o.tasks_file.string(), target_name(o.target),
                     record.switch_name, control_channel, o.endpoint.str(), changes.size(), changes.size() == 1 ? "" : "s",
                     o.dry_run ? ", dry run: nothing is executed" : "");
  for (const auto& c : changes) log << "#   " << c << "\n";
  if (changes.empty()) log << "ok: the switch already runs this configuration\n";
  return !changes.empty();
}

// After the changes verified: record the new configuration as the deployed one (or, in a
// dry run, say that nothing ran). Returns the number of changes.
std::size_t finish_task(const TaskOptions& o, ProcessRunner& runner, std::ostream& log, SwitchState& state,
                        const DeploymentRecord& record, const RenderedProgram& next, std::size_t changes,
                        std::string_view control_channel) {
  if (runner.executes()) {
    write_new_rendered(state, next);
    state.commit(updated_record(record, o, next));
    log << fmt::format("ok: {} change{} applied and verified on {} {}\n", changes, changes == 1 ? "" : "s",
                       control_channel, o.endpoint.str());
  } else {
    log << "-- dry run complete: nothing was executed\n";
  }
  return changes;
}

namespace {

template <typename Change>
bool announce_plan(const TaskOptions& o, std::ostream& log, const DeploymentRecord& record,
                   std::string_view control_channel, const std::vector<Change>& changes) {
  std::vector<std::string> lines;
  for (const auto& c : changes) lines.push_back(c.describe());
  return announce_task_plan(o, log, record, control_channel, lines);
}

// The rendered user_config.json spells metadata keys our way; the card runs them as its
// build spells them. The deployment record holds that mapping; a key it lacks (a table that
// had no rules when deployed) is looked up in the running design's pif_design.json.
RteKeyMap card_key_map(const TaskOptions& o, const SwitchState& state, const DeploymentRecord& record,
                       const RteConfig& wanted) {
  RteKeyMap map;
  if (record.rte_keys.is_null()) return map;  // deployed by an edgep4 that loaded keys as rendered
  const fs::path deployment = state.current_dir() / "deployment.json";
  map = rte_key_map_from_json(record.rte_keys, deployment.string());
  const fs::path design_file = state.current_dir() / "pif" / "pif_design.json";
  std::error_code ec;
  const nlohmann::json design =
      fs::is_regular_file(design_file, ec) ? JsonDocument::load(design_file).raw() : nlohmann::json::object();
  try {
    map_rte_metadata_keys(wanted, design, design_file.string(), map);
  } catch (const RuntimeError& e) {
    throw InputError(fmt::format("{}: {}. Nothing was changed.", o.tasks_file.string(), e.what()));
  }
  return map;
}

std::size_t task_agilio(const TaskOptions& o, ProcessRunner& runner, std::ostream& log, SwitchState& state,
                        const DeploymentRecord& recorded, const RenderedProgram& rendered) {
  const fs::path deployed_file = state.current_dir() / "rendered" / "user_config.json";
  const auto deployed = load_rte_config(deployed_file);
  const auto logical = parse_rte_config(nlohmann::json::parse(file_of(rendered, "user_config.json")),
                                        o.tasks_file.string() + " (rendered user_config.json)");
  const RteKeyMap keys = card_key_map(o, state, recorded, logical);
  const RteConfig wanted = respell_rte_keys(logical, keys);
  // What the slot records from now on: the configuration as the card runs it.
  RenderedProgram next = rendered;
  if (!describe_respelt_keys(keys).empty())
    next.files["user_config.json"] =
        dump_json_rows(respell_rte_keys(nlohmann::ordered_json::parse(file_of(rendered, "user_config.json")), keys)) + "\n";
  DeploymentRecord record = recorded;
  if (!recorded.rte_keys.is_null()) record.rte_keys = rte_key_map_to_json(keys);
  const auto plan = plan_rte_changes(deployed, wanted);
  if (!plan.unexpressible.empty())
    throw InputError(fmt::format("{}: cannot be applied with rule edits on {}: {}. Run edgep4 render and edgep4 deploy "
                                 "instead. Nothing was changed.",
                                 o.tasks_file.string(), o.endpoint.str(), fmt::join(plan.unexpressible, "; ")));
  if (!announce_plan(o, log, record, "RTE", plan.changes)) return 0;
  const std::string rtecli = resolve_tool("rtecli", sdk_tool_dirs(o.sdk), o.dry_run, log,
                                          "install the Netronome Agilio SDK 6.x or pass --sdk DIR");
  RteClient rte(runner, rtecli, o.endpoint, o.query_timeout);

  log << "-- reach\n";
  if (runner.executes()) {
    if (auto why = tcp_connect_error(o.endpoint, o.connect_timeout))
      throw StepFailure("reach", fmt::format("RTE {} is not reachable: {}. Nothing was changed.", o.endpoint.str(), *why));
    state.begin();
  }
  // The switch must still hold what was recorded, or the diff would be against fiction.
  const auto drift = rte.verify("reach", deployed, RteClient::Registers::skip);
  if (!drift.empty())
    throw StepFailure("reach", fmt::format("the switch no longer matches the recorded deployment ({}):\n  {}\nRedeploy "
                                           "with edgep4 deploy. Nothing was changed.",
                                           deployed_file.string(), fmt::join(drift, "\n  ")));
  std::vector<RteChange> applied;
  try {
    log << "-- apply\n";
    for (const auto& c : plan.changes) {
      rte.run("apply", c.rtecli_args(), false);
      applied.push_back(c);
    }
    log << "-- verify\n";
    const auto diffs = rte.verify("verify", wanted, RteClient::Registers::skip);
    if (!diffs.empty())
      throw StepFailure("verify", fmt::format("{} difference{} after the changes:\n  {}", diffs.size(),
                                              diffs.size() == 1 ? "" : "s", fmt::join(diffs, "\n  ")));
  } catch (const std::exception& e) {
    log << "-- rollback\n";
    std::string message = e.what();
    try {
      for (auto it = applied.rbegin(); it != applied.rend(); ++it) rte.run("rollback", it->inverse().rtecli_args(), false);
      const auto back = rte.verify("rollback", deployed, RteClient::Registers::skip);
      message += back.empty() ? fmt::format("\nrolled back: {} change{} undone; the switch runs the recorded configuration "
                                            "again (verified)",
                                            applied.size(), applied.size() == 1 ? "" : "s")
                              : fmt::format("\nROLLBACK INCOMPLETE: after undoing, the read-back differs:\n  {}",
                                            fmt::join(back, "\n  "));
    } catch (const std::exception& r) {
      message += fmt::format("\nROLLBACK FAILED, the switch state is unknown: {}\nredeploy with edgep4 deploy", r.what());
    }
    state.discard();
    throw RuntimeError(message);
  }
  return finish_task(o, runner, log, state, record, next, plan.changes.size(), "RTE");
}

std::size_t task_bmv2(const TaskOptions& o, ProcessRunner& runner, std::ostream& log, SwitchState& state,
                      const DeploymentRecord& record, const RenderedProgram& next) {
  const fs::path deployed_file = state.current_dir() / "rendered" / "commands.txt";
  const auto deployed = parse_cli_program(read_text_file(deployed_file), deployed_file.string());
  const auto wanted = parse_cli_program(file_of(next, "commands.txt"), o.tasks_file.string() + " (rendered commands.txt)");
  const auto plan = plan_cli_changes(deployed, wanted);
  if (!announce_plan(o, log, record, "Thrift", plan.changes)) return 0;
  const std::string cli = resolve_tool("simple_switch_CLI", {}, o.dry_run, log, "install BMv2 or put simple_switch_CLI on PATH");
  auto session = [&](const std::string& step, const std::vector<std::string>& lines) {
    ProcessRequest req;
    req.argv = {cli, "--thrift-ip", o.endpoint.host, "--thrift-port", std::to_string(o.endpoint.port)};
    std::string in;
    for (const auto& l : lines) in += l + "\n";
    req.stdin_data = in;
    req.timeout = o.query_timeout;
    const auto r = run_step(runner, step, std::move(req));
    return split_cli_output(r.out, lines.size());
  };

  log << "-- reach\n";
  if (runner.executes()) {
    if (auto why = tcp_connect_error(o.endpoint, o.connect_timeout))
      throw StepFailure("reach", fmt::format("no BMv2 switch answers on Thrift {}: {}. Nothing was changed.",
                                             o.endpoint.str(), *why));
    state.begin();
  }
  // Read the switch: it must match the record, and the dump gives the entry handles.
  std::vector<std::string> tables = deployed.tables();
  for (const auto& t : wanted.tables())
    if (std::find(tables.begin(), tables.end(), t) == tables.end()) tables.push_back(t);
  std::vector<std::string> dumps;
  for (const auto& t : tables) dumps.push_back("table_dump " + t);
  const auto read = session("reach", dumps);
  std::map<std::string, unsigned long> handles;
  if (runner.executes()) {
    std::vector<std::string> drift;
    for (std::size_t i = 0; i < tables.size(); ++i) {
      const auto dumped = parse_table_dump(read[i], "simple_switch_CLI table_dump " + tables[i]);
      for (const auto& e : dumped.entries) handles[cli_dumped_key(tables[i], e)] = e.handle;
      const auto d = diff_cli_table(tables[i], deployed, dumped);
      drift.insert(drift.end(), d.begin(), d.end());
    }
    if (!drift.empty())
      throw StepFailure("reach", fmt::format("the switch no longer matches the recorded deployment ({}):\n  {}\nRedeploy "
                                             "with edgep4 deploy. Nothing was changed.",
                                             deployed_file.string(), fmt::join(drift, "\n  ")));
  }
  auto handle_of = [&](const CliTableEntry& e) -> std::optional<unsigned long> {
    auto it = handles.find(cli_entry_key(e));
    if (it == handles.end()) return std::nullopt;
    return it->second;
  };
  std::vector<std::string> lines;
  for (const auto& c : plan.changes) lines.push_back(cli_line(c, handle_of(c.kind == CliChange::Kind::modify ? *c.before : c.entry)));

  log << "-- apply\n";
  std::vector<std::string> out;
  try {
    out = session("apply", lines);
  } catch (const std::exception& e) {
    // The session died: which lines ran is unknown. Only a read-back can say what the
    // switch holds; undoing blindly could delete entries that were never added.
    std::string message = e.what();
    try {
      std::vector<std::string> diffs;
      const auto check = session("rollback", dumps);
      for (std::size_t i = 0; i < tables.size(); ++i) {
        const auto d = diff_cli_table(tables[i], deployed, parse_table_dump(check[i], "table_dump " + tables[i]));
        diffs.insert(diffs.end(), d.begin(), d.end());
      }
      message += diffs.empty() ? std::string("\nnothing was applied: the switch runs the recorded configuration (verified)")
                               : fmt::format("\nTHE SWITCH STATE IS UNKNOWN: it differs from the recorded configuration:"
                                             "\n  {}\nredeploy with edgep4 deploy",
                                             fmt::join(diffs, "\n  "));
    } catch (const std::exception& r) {
      message += fmt::format("\nTHE SWITCH STATE IS UNKNOWN: it could not be read back ({}); redeploy with edgep4 deploy",
                             r.what());
    }
    state.discard();
    throw RuntimeError(message);
  }
  std::vector<std::size_t> done;
  std::string first_error;
  for (std::size_t i = 0; i < plan.changes.size(); ++i) {
    const auto err = runner.executes() ? cli_error(out[i]) : std::nullopt;
    if (!err) {
      done.push_back(i);
      const auto at = out[i].find("added with handle ");
      if (plan.changes[i].kind == CliChange::Kind::add && at != std::string::npos)
        handles[cli_entry_key(plan.changes[i].entry)] = std::stoul(out[i].substr(at + 18));
    } else if (first_error.empty()) {
      first_error = fmt::format("step 'apply' failed: simple_switch_CLI rejected '{}': {}", lines[i], *err);
    }
  }
  std::string failure = first_error;
  if (failure.empty()) {
    log << "-- verify\n";
    std::vector<std::string> diffs;
    const auto check = session("verify", dumps);
    if (runner.executes())
      for (std::size_t i = 0; i < tables.size(); ++i) {
        const auto d = diff_cli_table(tables[i], wanted, parse_table_dump(check[i], "table_dump " + tables[i]));
        diffs.insert(diffs.end(), d.begin(), d.end());
      }
    if (!diffs.empty())
      failure = fmt::format("step 'verify' failed: {} difference{} after the changes:\n  {}", diffs.size(),
                            diffs.size() == 1 ? "" : "s", fmt::join(diffs, "\n  "));
  }
  if (!failure.empty()) {
    log << "-- rollback\n";
    std::vector<std::string> undo;
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      const CliChange inv = inverse(plan.changes[*it]);
      undo.push_back(cli_line(inv, handle_of(inv.kind == CliChange::Kind::modify ? *inv.before : inv.entry)));
    }
    try {
      std::vector<std::string> problems;
      if (!undo.empty()) {
        const auto undone = session("rollback", undo);
        for (std::size_t i = 0; i < undo.size(); ++i)
          if (auto err = cli_error(undone[i])) problems.push_back(undo[i] + ": " + *err);
      }
      if (problems.empty() && runner.executes()) {
        const auto check = session("rollback", dumps);
        for (std::size_t i = 0; i < tables.size(); ++i) {
          const auto d = diff_cli_table(tables[i], deployed, parse_table_dump(check[i], "table_dump " + tables[i]));
          problems.insert(problems.end(), d.begin(), d.end());
        }
      }
      failure += problems.empty()
                     ? fmt::format("\nrolled back: {} change{} undone; the switch runs the recorded configuration again "
                                   "(verified)",
                                   done.size(), done.size() == 1 ? "" : "s")
                     : fmt::format("\nROLLBACK INCOMPLETE:\n  {}\nredeploy with edgep4 deploy", fmt::join(problems, "\n  "));
    } catch (const std::exception& r) {
      failure += fmt::format("\nROLLBACK FAILED, the switch state is unknown: {}", r.what());
    }
    state.discard();
    throw RuntimeError(failure);
  }
  return finish_task(o, runner, log, state, record, next, plan.changes.size(), "Thrift");
}

// eBPF: map writes through the pins the deployment recorded.
std::size_t task_ebpf(const TaskOptions& o, ProcessRunner& runner, std::ostream& log, SwitchState& state,
                      const DeploymentRecord& record, const RenderedProgram& next) {
  const auto maps_file = ebpf::parse_maps_file(file_of(next, std::string(ebpf::kMapsFile)), o.tasks_file.string());
  const fs::path pins = record.ebpf.is_object() ? fs::path(record.ebpf.value("pin_dir", std::string())) : fs::path();
  if (pins.empty())
    throw InputError(fmt::format("the recorded eBPF deployment of '{}' names no pin directory: deploy again",
                                 record.switch_name));
  // The lock first, as the P4 targets take it: no deploy may swap the pins under the plan.
  if (runner.executes()) state.begin();
  auto maps = ebpf::MapSet::open_pinned(pins, maps_file.layouts);
  const auto plan = ebpf::plan_map_changes(maps, maps_file.layouts, maps_file.entries);
  if (!announce_plan(o, log, record, "pinned maps of", plan)) {
    state.discard();
    return 0;
  }
  if (!runner.executes()) {
    log << "-- dry run complete: nothing was executed\n";
    return 0;
  }
  log << "-- apply\n";
  try {
    ebpf::apply_map_changes(maps, maps_file.layouts, plan);
  } catch (const std::exception&) {
    state.discard();
    throw;
  }
  log << "-- verify\n";
  const auto diffs = ebpf::verify_map_state(maps, maps_file.layouts, maps_file.entries);
  if (!diffs.empty()) {
    log << "-- rollback\n";
    const auto problems = ebpf::undo_map_changes(maps, maps_file.layouts, plan);
    state.discard();
    throw RuntimeError(fmt::format(
        "step 'verify' failed: {} difference{} after the changes:\n  {}\n{}", diffs.size(), diffs.size() == 1 ? "" : "s",
        fmt::join(diffs, "\n  "),
        problems.empty() ? fmt::format("rolled back: {} changes undone", plan.size())
                         : fmt::format("ROLLBACK INCOMPLETE:\n  {}", fmt::join(problems, "\n  "))));
  }
  return finish_task(o, runner, log, state, record, next, plan.size(), "eBPF switch");
}

}  // namespace

DeploymentRecord recorded_deployment(const TaskOptions& o, const SwitchState& state) {
  auto record = state.current_record();
  if (!record) {
    const std::string state_flag =
        o.state_root == default_state_root() ? "" : fmt::format(" --state-dir {}", o.state_root.string());
    const std::string channel = o.p4runtime ? "--p4runtime" : "--rte";
    throw InputError(fmt::format(
        "no deployment recorded for the {0} switch at {1} (in {2}): render and deploy a design first, e.g.\n"
        "  edgep4 render --tasks {3} --target {0} -o rendered\n"
        "  edgep4 deploy --target {0} --dir rendered {5} {1}{4}",
        target_name(o.target), o.endpoint.str(), state.dir().string(), o.tasks_file.string(), state_flag, channel));
  }
  return *record;
}

std::size_t run_task(const TaskOptions& o, ProcessRunner& runner, std::ostream& log) {
  // The tasks file first: a broken one is reported as such whatever the switch holds.
  const auto next = render_task_program(o);
  SwitchState state(o.state_root, o.target, o.endpoint);
  const auto record = recorded_deployment(o, state);
  if (!record.p4runtime.is_null())
    throw InputError(fmt::format("the {} switch at {} was deployed over P4Runtime: change it with task --p4runtime {}",
                                 target_name(o.target), o.endpoint.str(), o.endpoint.str()));
  check_same_program(o, next, state.current_dir() / "rendered");
  if (o.target == DeployTarget::agilio) return task_agilio(o, runner, log, state, record, next);
  if (o.target == DeployTarget::ebpf) return task_ebpf(o, runner, log, state, record, next);
  return task_bmv2(o, runner, log, state, record, next);
}

}  // namespace edgep4
