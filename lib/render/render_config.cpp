#include "render_config.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "json_rows.h"
#include "p4_names.h"
#include "pose_table_formats.h"

namespace edgep4 {
namespace nm = p4names;
using OrderedJson = nlohmann::ordered_json;  // key order as written: stable files
using wire::TaskKind;

namespace {

const TaskBinding* pose_binding(const TaskConfig& c) {
  for (const auto& b : c.bindings)
    if (b.kind == TaskKind::pose_correction) return &b;
  return nullptr;
}

std::string rte(std::string_view name) { return nm::rte_qualified(nm::kIngressControl, name); }
std::string bmv2(std::string_view name) { return nm::bmv2_qualified(nm::kIngressControl, name); }

std::string rte_value(std::uint64_t v, bool is_port) {
  return is_port ? rte_port_name(static_cast<std::uint16_t>(v)) : std::to_string(v);
}

OrderedJson rte_rule(const ConfigEntry& e) {
  OrderedJson action = {{"type", rte(e.action)}};
  if (!e.params.empty()) {
    OrderedJson data = OrderedJson::object();
    for (const auto& p : e.params) data[p.name] = {{"value", rte_value(p.value, p.is_port)}};
    action["data"] = data;
  }
  if (e.is_default) return {{"name", "default"}, {"action", action}};
  OrderedJson match = OrderedJson::object();
  for (const auto& m : e.match)
    match[m.is_metadata ? nm::rte_metadata_field(m.field) : m.field] = {{"value", rte_value(m.value, m.is_port)}};
  return {{"name", e.rule_name}, {"match", match}, {"action", action}};
}

OrderedJson bmv2_entry(const ConfigEntry& e) {
  OrderedJson params = OrderedJson::object();
  for (const auto& p : e.params) params[p.name] = p.value;
  OrderedJson out = {{"table", bmv2(e.table)}, {"action_name", bmv2(e.action)}, {"action_params", params}};
  if (e.is_default) {
    out["default_action"] = true;
  } else {
    OrderedJson match = OrderedJson::object();
    for (const auto& m : e.match) match[m.is_metadata ? nm::bmv2_metadata_field(m.field) : m.field] = m.value;
    out["match"] = match;
  }
  return out;
}

std::string cli_line(const ConfigEntry& e) {
  std::string line = e.is_default ? fmt::format("table_set_default {} {}", bmv2(e.table), bmv2(e.action))
                                  : fmt::format("table_add {} {}", bmv2(e.table), bmv2(e.action));
  if (!e.is_default) {
    for (const auto& m : e.match) line += fmt::format(" {}", m.value);
    line += " =>";
  }
  for (const auto& p : e.params) line += fmt::format(" {}", p.value);
  return line;
}

std::vector<std::string_view> tremor_register_names(RenderTarget target) {
  std::vector<std::string_view> names{nm::kRegTremorValid, nm::kRegTremorX,  nm::kRegTremorY,
                                      nm::kRegTremorZ,     nm::kRegTremorB1, nm::kRegTremorB2};
  if (target == RenderTarget::bmv2) {
    names.push_back(nm::kRegTremorLastTs);
  } else {
    names.push_back(nm::kRegTremorLastSec);
    names.push_back(nm::kRegTremorLastNs);
  }
  return names;
}

}  // namespace

std::string rte_port_name(std::uint16_t port) {
  constexpr std::uint16_t kVirtualBase = 0x300;
  if (port < kVirtualBase) return fmt::format("p{}", port);
  if (port < kVirtualBase + 0x100) return fmt::format("v0.{}", port - kVirtualBase);
  return std::to_string(port);
}

std::vector<ConfigEntry> task_config_entries(const TaskConfig& c, RenderTarget target) {
  std::vector<ConfigEntry> out;
  const std::string port_field(nm::kIngressPortField);
  const std::string task_id(nm::kTaskKeyTaskId);

  out.push_back({std::string(nm::kRouteTable), "default", {}, std::string(nm::kActionNoRoute), {}, true});
  for (const auto& r : c.forwarding) {
    out.push_back({std::string(nm::kRouteTable), fmt::format("in_port_{}", r.in_port),
                   {{false, port_field, r.in_port, true}}, std::string(nm::kActionRouteTo),
                   {{std::string(nm::kRouteToParams[0]), r.out_port, true}}, false});
  }

  const std::string unknown(c.unknown_tid == UnknownTidAction::drop ? nm::kActionUnknownDrop : nm::kActionUnknownForward);
  out.push_back({std::string(nm::kTaskTable), "default", {}, unknown, {}, true});

  const auto sessions = clone_sessions(c);
  for (std::size_t i = 0; i < c.bindings.size(); ++i) {
    const TaskBinding& b = c.bindings[i];
    ConfigEntry e;
    e.rule_name = b.name;
    e.match.push_back({true, task_id, b.task_id, false});
    if (b.ingress_port) {
      e.table = nm::kTaskPortTable;
      e.match.push_back({false, port_field, *b.ingress_port, true});
    } else {
      e.table = nm::kTaskTable;
    }
    const auto param = [&](std::string_view name, std::uint64_t v) { e.params.push_back({std::string(name), v}); };
    switch (b.kind) {
      case TaskKind::forward:
        e.action = nm::kActionBindForward;
        param(nm::kBindForwardParams[0], i);
        break;
      case TaskKind::tremor_suppression:
        e.action = nm::kActionBindTremor;
        param(nm::kBindTremorParams[0], i);
        param(nm::kBindTremorParams[1], b.tremor.threshold_units);
        param(nm::kBindTremorParams[2], b.tremor.force_on_button_change ? 1 : 0);
        param(nm::kBindTremorParams[3], std::uint64_t{b.tremor.heartbeat_ms} * kHeartbeatUnitsPerMs);
        break;
      case TaskKind::pose_correction:
        e.action = nm::kActionBindPose;
        param(nm::kBindPoseParams[0], i);
        param(nm::kBindPoseParams[1], b.pose.fsr_threshold);
        param(nm::kBindPoseParams[2], b.pose.grip_ok_threshold);
        if (target != RenderTarget::agilio) param(nm::kBindPoseParams[3], clone_session_for_port(sessions, b.pose.robot_port));
        break;
    }
    out.push_back(std::move(e));
  }
  // Agilio: the clone's destination as action data, a rule per pose binding (p4_names.h).
  if (target == RenderTarget::agilio) {
    for (std::size_t i = 0; i < c.bindings.size(); ++i) {
      const TaskBinding& b = c.bindings[i];
      if (b.kind != TaskKind::pose_correction) continue;
      out.push_back({std::string(nm::kCloneTable), b.name, {{true, std::string(nm::kCloneKeyBinding), i, false}},
                     std::string(nm::kActionCloneToRobot),
                     {{std::string(nm::kCloneToRobotParams[0]), std::uint64_t{nm::kNfpCloneToPort} | b.pose.robot_port}},
                     false});
    }
  }
  return out;
}

std::string render_rte_user_config(const TaskConfig& c) {
  OrderedJson tables = OrderedJson::object();
  for (const auto& e : task_config_entries(c, RenderTarget::agilio)) {
    OrderedJson& t = tables[rte(e.table)];
    if (e.is_default) t["default_rule"] = rte_rule(e);
    else t["rules"].push_back(rte_rule(e));
  }
  // The pose table's rules (32 641 for a 16x16 array) are written as rows, not built as JSON.
  std::vector<JsonRowSource> rows;
  if (const TaskBinding* pose = pose_binding(c)) {
    tables.update(pose_table_rte_tables_streamed(rows.size()));
    rows.push_back(pose_table_rte_rules(pose->pose.table));
  }

  OrderedJson registers = OrderedJson::array();
  const std::size_t count = std::max<std::size_t>(c.bindings.size(), 1);
  for (std::string_view r : tremor_register_names(RenderTarget::agilio))
    // The RTE names a register by its bare P4 name, whatever control declares it (rtecli's
    // GetRegisterByName compares reg.name; public Agilio programs write "matrix_table_a00").
    registers.push_back({{"register", std::string(r)}, {"name", std::string(r) + "_init"}, {"index", 0}, {"count", count},
                         {"value", "0"}});

  // No multicast groups: the NFP clones to the port in clone_spec, never through a group
  // (generated pif_pkt_clone.c; groups are named mg<N> with N < 16 and serve replication).
  OrderedJson out = {{"tables", tables}, {"registers", {{"configs", registers}}}};
  return dump_json_rows(out, rows) + "\n";
}

std::string render_bmv2_runtime_json(const TaskConfig& c) {
  OrderedJson entries = OrderedJson::array();
  for (const auto& e : task_config_entries(c, RenderTarget::bmv2)) entries.push_back(bmv2_entry(e));
  // Then the pose table's entries, written as rows rather than built as JSON.
  const TaskBinding* pose = pose_binding(c);
  const JsonRowSource pose_rows = pose ? pose_table_bmv2_rows(pose->pose.table) : JsonRowSource{};
  const JsonRowSource table_entries{entries.size() + pose_rows.count, [&](std::size_t i, std::string& out) {
                                      if (i < entries.size()) out += entries[i].dump();
                                      else pose_rows.write_row(i - entries.size(), out);
                                    }};
  OrderedJson sessions = OrderedJson::array();
  for (const auto& s : clone_sessions(c))
    sessions.push_back({{"clone_session_id", s.id}, {"replicas", {{{"egress_port", s.port}, {"instance", 1}}}}});
  OrderedJson out = {{"target", "bmv2"},
              {"p4info", "main.p4info.txt"},
              {"bmv2_json", "main.json"},
              {"table_entries", json_row_placeholder(0)},
              {"clone_session_entries", sessions}};
  return dump_json_rows(out, {table_entries}) + "\n";
}

std::string render_bmv2_commands(const TaskConfig& c) {
  std::string out = "# simple_switch_CLI commands for main.p4 (generated by edgep4 render).\n";
  out += "# Registers first: per-binding tremor state starts empty.\n";
  for (std::string_view r : tremor_register_names(RenderTarget::bmv2)) out += fmt::format("register_reset {}\n", bmv2(r));
  const auto sessions = clone_sessions(c);
  if (!sessions.empty()) out += "# One clone session per robot port (pose_correct clones the frame to it).\n";
  for (const auto& s : sessions) out += fmt::format("mirroring_add {} {}\n", s.id, s.port);
  out += "# Forwarding and task bindings.\n";
  for (const auto& e : task_config_entries(c, RenderTarget::bmv2)) out += cli_line(e) + "\n";
  if (const TaskBinding* pose = pose_binding(c)) {
    out += "# Pose-correction table (gen-table's rules for the pose-correction bindings' table).\n";
    out += pose_table_cli_commands(pose->pose.table);
  }
  return out;
}

}  // namespace edgep4
