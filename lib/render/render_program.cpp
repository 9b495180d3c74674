#include "render_program.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "error.h"
#include "identifier.h"
#include "p4_names.h"
#include "pose_table.h"
#include "render_wire_data.h"
#include "wire_format.h"

namespace edgep4 {
namespace nm = p4names;
using nlohmann::json;
using wire::TaskKind;

namespace {

// BMv2's egress_spec is bit<9> and 511 is simple_switch's drop port.
constexpr unsigned kBmv2MaxPort = 510;

std::string status_bits(wire::GripStatus s) {
  return hex16(static_cast<unsigned>(s) << wire::kGripStatusShift);
}


void check_port(const TaskConfig& c, RenderTarget target, const std::string& field, unsigned port) {
  if (target == RenderTarget::bmv2 && port > kBmv2MaxPort)
    throw_field_error(c.source, field, std::to_string(port),
                      fmt::format("BMv2 ports are 9 bits and 511 drops; use 0..{}", kBmv2MaxPort));
}

// Where each telemetry field comes from (model: SwitchModel::emit). A field added to
// wire_format.h without a source here fails the build (-Wswitch) or, at run time, render.
std::pair<std::string, std::string> telemetry_source(wire::TelemetryField f, RenderTarget target) {
  using wire::TelemetryField;
  const bool agilio = target == RenderTarget::agilio;
  switch (f) {
    case TelemetryField::ingress_ts:
      return {"meta.edge.ingress_ts", agilio ? "MAC clock at ingress: seconds 63:32, nanoseconds 31:0"
                                             : "ingress_global_timestamp, microseconds"};
    case TelemetryField::egress_ts:
      if (agilio) return {"meta.intrinsic_metadata.current_global_timestamp", "MAC clock read in egress, same format"};
      return {"standard_metadata.egress_global_timestamp", "egress_global_timestamp, microseconds"};
    case TelemetryField::packet_length: return {"meta.edge.frame_length", "ingress frame length without telemetry"};
    case TelemetryField::ingress_port: return {"meta.edge.ingress_port", "ingress port"};
    case TelemetryField::egress_port: return {"standard_metadata.egress_port", "egress port"};
    case TelemetryField::flags:
      return {fmt::format("TELEMETRY_VERSION_BITS | TELEMETRY_CLOCK_BITS | ((bit<16>)meta.edge.task_kind << {}) | "
                          "meta.edge.tel_flags",
                          wire::kTelemetryTaskShift),
              "version, clock, task kind, FLAG_* bits"};
  }
  throw RuntimeError(fmt::format("render: no telemetry source for field {}", static_cast<unsigned>(f)));
}

json name_table() {
  auto s = [](std::string_view v) { return std::string(v); };
  return {
      {"ingress", s(nm::kIngressControl)},
      {"egress", s(nm::kEgressControl)},
      {"route_table", s(nm::kRouteTable)},
      {"route_to", s(nm::kActionRouteTo)},
      {"no_route", s(nm::kActionNoRoute)},
      {"task_port_table", s(nm::kTaskPortTable)},
      {"task_table", s(nm::kTaskTable)},
      {"task_id", s(nm::kTaskKeyTaskId)},
      {"bind_forward", s(nm::kActionBindForward)},
      {"bind_tremor", s(nm::kActionBindTremor)},
      {"bind_pose", s(nm::kActionBindPose)},
      {"unknown_forward", s(nm::kActionUnknownForward)},
      {"unknown_drop", s(nm::kActionUnknownDrop)},
      {"pose_table", s(nm::kPoseTable)},
      {"se", s(nm::kPoseKeySe)},
      {"es", s(nm::kPoseKeyEs)},
      {"all_active", s(nm::kPoseKeyAllActive)},
      {"pose_correct", s(nm::kActionPoseCorrect)},
      {"pose_grip_ok", s(nm::kActionPoseGripOk)},
      {"pose_no_tool", s(nm::kActionPoseNoTool)},
      {"pose_none", s(nm::kActionPoseNone)},
      {"clone_table", s(nm::kCloneTable)},
      {"clone_key", s(nm::kCloneKeyBinding)},
      {"clone_to_robot", s(nm::kActionCloneToRobot)},
      {"clone_spec", s(nm::kCloneToRobotParams[0])},
      {"clone_requested", s(nm::kRegCloneRequested)},
      {"clone_seen", s(nm::kRegCloneSeen)},
      {"clone_seen_marker", fmt::format("0x{:x}", nm::kCloneSeenMarker)},
  };
}

// Tremor registers: {key, name, bits, description}; the clock register differs by target.
json tremor_registers(RenderTarget target, json& by_key) {
  struct Reg {
    const char* key;
    std::string_view name;
    unsigned bits;
    const char* description;
    bool frame_field = false;  // holds the header field `key` of the last forwarded frame
  };
  using wire::CoordField;
  using wire::field_bits;
  std::vector<Reg> regs{{"valid", nm::kRegTremorValid, 1, "1 once a frame of the binding was forwarded"},
                        {"x", nm::kRegTremorX, field_bits(CoordField::x), "x of the last forwarded frame", true},
                        {"y", nm::kRegTremorY, field_bits(CoordField::y), "y of the last forwarded frame", true},
                        {"z", nm::kRegTremorZ, field_bits(CoordField::z), "z of the last forwarded frame", true},
                        {"b1", nm::kRegTremorB1, field_bits(CoordField::b1), "b1 of the last forwarded frame", true},
                        {"b2", nm::kRegTremorB2, field_bits(CoordField::b2), "b2 of the last forwarded frame", true}};
  if (target == RenderTarget::bmv2) {
    regs.push_back({"last_ts", nm::kRegTremorLastTs, 48, "its ingress_global_timestamp (us)"});
  } else {
    regs.push_back({"last_sec", nm::kRegTremorLastSec, 32, "its ingress timestamp, seconds"});
    regs.push_back({"last_ns", nm::kRegTremorLastNs, 32, "its ingress timestamp, nanoseconds"});
  }
  json list = json::array();
  for (const auto& r : regs) {
    json item = {{"name", std::string(r.name)}, {"bits", r.bits}, {"description", r.description}};
    // metadata's old_<field> holds what these registers hold, at the same width.
    item["old_field"] = r.frame_field ? json(r.key) : json(false);
    list.push_back(std::move(item));
    by_key[r.key] = std::string(r.name);
  }
  return list;
}

json coordinate_access() {
  json access = json::object();
  for (const auto& f : wire::kCoordinateFixedFields) {
    access[std::string(f.name)] = {
        {"c_get", fmt::format("PIF_HEADER_GET_{}___{}", nm::kCoordinateHeader, f.name)},
        {"c_set", fmt::format("PIF_HEADER_SET_{}___{}", nm::kCoordinateHeader, f.name)}};
  }
  return access;
}

}  // namespace

std::string_view render_target_name(RenderTarget t) {
  switch (t) {
    case RenderTarget::agilio: return "agilio";
    case RenderTarget::bmv2: return "bmv2";
    case RenderTarget::ebpf: return "ebpf";
  }
  return "unknown";
}

std::optional<RenderTarget> parse_render_target(std::string_view name) {
  if (name == "agilio") return RenderTarget::agilio;
  if (name == "bmv2") return RenderTarget::bmv2;
  if (name == "ebpf") return RenderTarget::ebpf;
  return std::nullopt;
}

std::vector<CloneSession> clone_sessions(const TaskConfig& config) {
  std::set<std::uint16_t> ports;
  for (const auto& b : config.bindings)
    if (b.kind == TaskKind::pose_correction) ports.insert(b.pose.robot_port);
  std::vector<CloneSession> out;
  for (std::uint16_t p : ports) out.push_back({kFirstCloneSession + static_cast<std::uint32_t>(out.size()), p});
  return out;
}

std::uint32_t clone_session_for_port(const std::vector<CloneSession>& sessions, std::uint16_t port) {
  for (const auto& s : sessions)
    if (s.port == port) return s.id;
  throw RuntimeError(fmt::format("render: no clone session for port {}", port));
}

PoseTableCapacity pose_table_capacity(RenderTarget target, std::optional<std::size_t> override_entries) {
  if (override_entries) return {*override_entries, fmt::format("--pose-table-capacity {}", *override_entries)};
  switch (target) {
    case RenderTarget::agilio:
      return {kAgilioTableMaxEntries, "the NFP classifier numbers a table's rules with 16 bits (docs/render.md)"};
    case RenderTarget::bmv2:
      return {kBmv2TableMaxEntries, "BMv2's largest table, 0xFFFFFF entries (docs/render.md)"};
    case RenderTarget::ebpf:
      return {kEbpfTableMaxEntries, "edgep4's cap on the BPF hash map, 0xFFFFFF entries (docs/render.md)"};
  }
  return {0, "unknown target"};
}

PoseTableFootprint pose_table_footprint(unsigned fsr_cells, const PoseTableCapacity& capacity) {
  PoseTableFootprint f;
  f.entries = pose_table_entry_count(fsr_cells);
  f.key_bits = 16 + 16 + 1;  // meta.se, meta.es: bit<16>; meta.all_active: bit<1> (p4_metadata.mustache)
  f.action_data_bits = static_cast<unsigned>(std::size(nm::kPoseParams)) * 16;
  // Every pair plus the specials (gen-table's count), rounded up to a square for headroom but
  // no larger than the target's table; never below the entries (check_renderable refuses those).
  const std::size_t square = std::max<std::size_t>(std::size_t{fsr_cells} * fsr_cells, 2);
  f.p4_size = std::max(std::min(square, capacity.entries), f.entries);
  return f;
}

void check_renderable(const TaskConfig& c, RenderTarget target, std::optional<std::size_t> capacity_override) {
  const TaskBinding* pose = first_pose_binding(c);
  for (std::size_t i = 0; i < c.bindings.size(); ++i) {
    const TaskBinding& b = c.bindings[i];
    const std::string at = fmt::format("bindings[{}]", i);
    require_code_identifier(b.name, c.source, at + ".name");
    if (b.ingress_port) check_port(c, target, at + ".ingress_port", *b.ingress_port);
    if (b.kind == TaskKind::pose_correction) {
      check_port(c, target, at + ".robot_port", b.pose.robot_port);
      if (&b != pose && !same_pose_table(b.pose.table, pose->pose.table))
        throw_field_error(c.source, at + ".table", b.pose.table_file.string(),
                          fmt::format("differs from {} ({}): the P4 program has one {}, so every pose-correction "
                                      "binding of a switch must use the same table",
                                      pose->pose.table_file.string(), pose->name, nm::kPoseTable));
      // The table must fit the target's before anything is written: on the card a table too
      // large fails at load time, after the program was built and the old one unloaded.
      const auto capacity = pose_table_capacity(target, capacity_override);
      const std::size_t entries = b.pose.table.entries.size();
      if (&b == pose && entries > capacity.entries)
        throw_field_error(c.source, at + ".table", b.pose.table_file.string(),
                          fmt::format("binding '{}': {} needs {} entries (C({}, 2) + 1 for {} FSR cells), more than "
                                      "the {} the {} target holds ({})",
                                      b.name, nm::kPoseTable, entries, b.pose.table.geometry.cells(),
                                      b.pose.table.geometry.cells(), capacity.entries, render_target_name(target),
                                      capacity.source));
    }
  }
  check_port(c, target, "ports.operator", c.operator_port);
  check_port(c, target, "ports.robot", c.robot_port);
  for (const auto& r : c.forwarding) {
    check_port(c, target, fmt::format("forwarding[in_port {}].in_port", r.in_port), r.in_port);
    check_port(c, target, fmt::format("forwarding[in_port {}].out_port", r.in_port), r.out_port);
  }
}

json program_template_data(const TaskConfig& c, RenderTarget target, std::optional<std::size_t> capacity_override) {
  const bool agilio = target == RenderTarget::agilio;
  json data;
  data["target"] = std::string(render_target_name(target));
  data["target_label"] = agilio ? "Netronome Agilio (nfp4build, SDK 6.x)"
                                : target == RenderTarget::ebpf ? "Linux eBPF (tc)" : "BMv2 simple_switch (p4c)";
  data["agilio"] = agilio;
  data["bmv2"] = target == RenderTarget::bmv2;
  data["ebpf_target"] = target == RenderTarget::ebpf;
  data["binding_count"] = std::max<std::size_t>(c.bindings.size(), 1);  // a register needs one element
  data["port_bits"] = agilio ? 16 : 9;
  data["port_note"] = agilio ? "Netronome: egress_spec is bit<16>" : "BMv2 v1model: bit<9>";
  data["names"] = name_table();
  data["names"]["unknown_default"] = std::string(c.unknown_tid == UnknownTidAction::drop ? nm::kActionUnknownDrop
                                                                                          : nm::kActionUnknownForward);
  // BMv2 keeps a clone's metadata only in annotated fields; clone3 on Agilio passes the struct.
  data["clone_keep"] = agilio ? "" : "@field_list(field_lists_t.pose_clone) ";

  json reg = json::object();
  data["tremor_registers"] = tremor_registers(target, reg);
  data["reg"] = reg;

  const json access = coordinate_access();
  data["access"] = access;
  json translation = json::array(), rotation = json::array(), params = json::array();
  static_assert(std::size(nm::kPoseParams) == 7);
  using wire::CoordField;
  // What each parameter acts on.
  const CoordField fields[] = {CoordField::x, CoordField::y, CoordField::z, CoordField::qx,
                               CoordField::qy, CoordField::qz, CoordField::qw};
  for (std::size_t i = 0; i < std::size(nm::kPoseParams); ++i) {
    const std::string param(nm::kPoseParams[i]);
    const std::string field(wire::field_spec(fields[i]).name);
    json item = {{"param", param},
                 {"field", field},
                 {"bits", wire::field_bits(fields[i])},
                 {"c_get", access[field]["c_get"]},
                 {"c_set", access[field]["c_set"]},
                 {"last", i + 1 == std::size(nm::kPoseParams)}};
    params.push_back(item);
    (i < 3 ? translation : rotation).push_back(item);
  }
  data["pose_params"] = params;
  data["pose_translation"] = translation;
  data["pose_rotation"] = rotation;

  json assignments = json::array();
  const auto layout = wire::telemetry_layout();
  for (std::size_t i = 0; i < layout.fields.size(); ++i) {
    const auto [expr, note] = telemetry_source(static_cast<wire::TelemetryField>(i), target);
    assignments.push_back({{"field", layout.fields[i].name}, {"bits", layout.fields[i].bits}, {"expr", expr},
                           {"note", note}});
  }
  data["telemetry_assignments"] = assignments;

  const unsigned cells = c.fsr_cells;
  json p4;
  p4["grip_bits"] = {{"grip_ok", status_bits(wire::GripStatus::grip_ok)},
                     {"no_tool", status_bits(wire::GripStatus::no_tool)},
                     {"corrected", status_bits(wire::GripStatus::corrected)}};
  p4["drop_call"] = agilio ? "mark_to_drop()" : "mark_to_drop(standard_metadata)";
  // The clock telemetry_source() reads, stated in telemetry.flags for `analyze`.
  const auto clock = agilio ? wire::TelemetryClockKind::agilio_mac : wire::TelemetryClockKind::bmv2_us;
  p4["telemetry_clock_bits"] = hex16(static_cast<unsigned>(clock) << wire::kTelemetryClockShift);
  p4["telemetry_clock_name"] = agilio ? "agilio_mac: MAC clock, seconds 63:32, nanoseconds 31:0" : "bmv2_us: microseconds";
  p4["task_table_size"] = unsigned{wire::kTaskIdMask} + 1;
  p4["clone_table_size"] = std::max<std::size_t>(c.bindings.size(), 1);  // a rule per pose binding
  p4["pose_table_size"] = pose_table_footprint(cells, pose_table_capacity(target, capacity_override)).p4_size;
  data["p4"] = p4;
  return data;
}

const TaskBinding* first_pose_binding(const TaskConfig& c) {
  for (const auto& b : c.bindings)
    if (b.kind == TaskKind::pose_correction) return &b;
  return nullptr;
}

unsigned fsr_columns(const TaskConfig& config) {
  const TaskBinding* pose = first_pose_binding(config);
  return pose ? pose->pose.table.geometry.columns : config.fsr_cells;
}

void add_fsr_cell_positions(nlohmann::json& data, const TaskConfig& config) {
  const unsigned columns = fsr_columns(config);
  for (auto& cell : data["fsr"]) {
    const unsigned i = cell["index"].get<unsigned>();
    cell["row"] = i / columns;
    cell["col"] = i % columns;
  }
}

}  // namespace edgep4
