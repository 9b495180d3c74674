#include "ebpf_maps.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "error.h"
#include "json_input.h"
#include "pose_table.h"
#include "render_program.h"
#include "switch_model.h"
#include "wire_format.h"

namespace edgep4::ebpf {
using OrderedJson = nlohmann::ordered_json;  // key order as written: stable files
using wire::TaskKind;

namespace {

// Ports are 16-bit numbers; interface indexes are looked up below kIfindexLimit. These maps are
// arrays, not hash maps: the verifier inlines an array lookup (a bounds check and an add),
// where a hash lookup costs a hash and a bucket walk, ~15 ns each on the benchmark machine.
constexpr std::size_t kPortMapEntries = 65536;
constexpr std::size_t kTaskPortEntries = 1024;  // as the P4 task_binding_port table

struct FieldSpec {
  const char* name;
  unsigned bytes;
  bool is_signed = false;
  bool is_lock = false;
  bool is_padding = false;
};

// A map field holding a coordinate_metadata field (or a correction added to one): its width
// and signedness are the wire field's.
FieldSpec coordinate_field(const char* name, wire::CoordField f) {
  return {name, wire::field_bits(f) / 8, wire::field_spec(f).is_signed};
}

// Lays the fields out as C does on the BPF target (each field at a multiple of its size,
// the struct padded to its largest member); the generated C asserts every offset.
std::vector<MapField> lay_out(const std::vector<FieldSpec>& specs, unsigned& size) {
  std::vector<MapField> out;
  unsigned offset = 0, align = 1;
  for (const auto& s : specs) {
    const unsigned a = s.bytes;
    offset = (offset + a - 1) / a * a;
    out.push_back({s.name, offset, s.bytes, s.is_signed, s.is_lock, s.is_padding});
    offset += s.bytes;
    align = std::max(align, a);
  }
  size = (offset + align - 1) / align * align;
  // The tail padding as named fields: every byte of a key or value is then some field's, so
  // what the control plane encodes is exactly value_size bytes and compares byte for byte.
  for (unsigned pad = 0; offset < size; ++pad) {
    unsigned bytes = 8;
    while (bytes > size - offset || offset % bytes != 0) bytes /= 2;
    out.push_back({fmt::format("tail_pad{}", pad), offset, bytes, false, false, true});
    offset += bytes;
  }
  return out;
}

MapLayout layout(std::string_view name, MapKind kind, std::size_t max_entries, std::string key_type,
                 const std::vector<FieldSpec>& key, std::string value_type, const std::vector<FieldSpec>& value,
                 std::string description, MapFiller filler = MapFiller::maps_json) {
  MapLayout m;
  m.name = std::string(name);
  m.kind = kind;
  m.max_entries = std::max<std::size_t>(max_entries, 1);
  m.key_type = std::move(key_type);
  m.value_type = std::move(value_type);
  m.key = lay_out(key, m.key_size);
  m.value = lay_out(value, m.value_size);
  m.description = std::move(description);
  m.filled_by = filler;
  return m;
}

std::string c_type(const MapField& f) {
  if (f.is_lock) return "struct bpf_spin_lock";
  return fmt::format("__{}{}", f.is_signed ? "s" : "u", f.bytes * 8);
}

OrderedJson field_json(const MapField& f) {
  OrderedJson j = {{"name", f.name}, {"offset", f.offset}, {"bytes", f.bytes}, {"signed", f.is_signed}};
  if (f.is_lock) j["lock"] = true;
  if (f.is_padding) j["padding"] = true;
  return j;
}

OrderedJson fields_json(const std::vector<FieldValue>& values) {
  OrderedJson j = OrderedJson::object();
  for (const auto& v : values) j[v.field] = v.value;
  return j;
}

OrderedJson entry_json(const MapEntry& e) { return {{"map", e.map}, {"key", fields_json(e.key)}, {"value", fields_json(e.value)}}; }

std::int64_t pose_action_code(PoseAction a) { return static_cast<std::int64_t>(a); }

}  // namespace

std::string_view map_kind_name(MapKind k) {
  switch (k) {
    case MapKind::hash: return "hash";
    case MapKind::array: return "array";
    case MapKind::percpu_array: return "percpu_array";
  }
  return "unknown";
}

std::string_view map_filler_name(MapFiller f) {
  switch (f) {
    case MapFiller::maps_json: return "maps.json";
    case MapFiller::deploy: return "deploy";
    case MapFiller::program: return "program";
  }
  return "unknown";
}

std::string_view map_kind_bpf_type(MapKind k) {
  switch (k) {
    case MapKind::hash: return "BPF_MAP_TYPE_HASH";
    case MapKind::array: return "BPF_MAP_TYPE_ARRAY";
    case MapKind::percpu_array: return "BPF_MAP_TYPE_PERCPU_ARRAY";
  }
  return "unknown";
}

std::vector<MapLayout> map_layouts(const TaskConfig& config, std::size_t pose_table_size) {
  const std::size_t bindings = std::max<std::size_t>(config.bindings.size(), 1);
  // port_bound (task_binding only): some binding of this task id is port-specific, so the
  // (task id, port) hash map is looked up first; without one that lookup is skipped.
  const std::vector<FieldSpec> binding_value = {{"heartbeat_ns", 8},      {"valid", 4},      {"binding", 4},
                                                {"kind", 4},              {"threshold", 4},  {"force_buttons", 4},
                                                {"fsr_threshold", 4},     {"grip_ok_threshold", 4}, {"clone_port", 4},
                                                {"port_bound", 4}};
  auto binding_layout = [&](std::string_view name, MapKind kind, std::size_t entries, const std::vector<FieldSpec>& key,
                            std::string key_type, std::string description) {
    return layout(name, kind, entries, std::move(key_type), key, "binding_value", binding_value, std::move(description));
  };
  std::vector<MapLayout> out;
  out.push_back(layout(kSettingsMap, MapKind::array, 1, "settings_key", {{"index", 4}}, "settings_value",
                       {{"unknown_tid_forward", 4}}, "what an unknown TID gets: 1 forward, 0 drop (unknown_tid)"));
  out.push_back(layout(kRouteMap, MapKind::array, kPortMapEntries, "route_key", {{"in_port", 4}}, "route_value",
                       {{"valid", 4}, {"out_port", 4}},
                       "forwarding: ingress port -> egress port; valid = 0 drops (model: rules::route)"));
  out.push_back(binding_layout(kTaskMap, MapKind::array, std::size_t{wire::kTaskIdMask} + 1, {{"task_id", 4}},
                               "task_key", "bind_task by task id (valid = 0: no task-id-only binding)"));
  out.push_back(binding_layout(kTaskPortMap, MapKind::hash, kTaskPortEntries, {{"task_id", 2}, {"port", 2}},
                               "task_port_key", "bind_task by (task id, ingress port), looked up first"));
  out.push_back(layout(kPoseMap, MapKind::hash, pose_table_size, "pose_key",
                       {{"se", 2}, {"es", 2}, {"all_active", 2}, {"pad", 2, false, false, true}}, "pose_value",
                       {{"action", 4},
                        coordinate_field("dx", wire::CoordField::x),
                        coordinate_field("dy", wire::CoordField::y),
                        coordinate_field("dz", wire::CoordField::z),
                        coordinate_field("qx", wire::CoordField::qx),
                        coordinate_field("qy", wire::CoordField::qy),
                        coordinate_field("qz", wire::CoordField::qz),
                        coordinate_field("qw", wire::CoordField::qw),
                        {"pad", 2, false, false, true}},
                       "pose_lookup on (se, es, all_active); action 0 correct, 1 grip_ok, 2 no_tool; no entry: pose_none"));
  out.push_back(layout(kTremorMap, MapKind::array, bindings, "tremor_key", {{"binding", 4}}, "tremor_value",
                       {{"last_ns", 8},
                        {"lock", 4, false, true},
                        {"valid", 4},
                        coordinate_field("x", wire::CoordField::x),
                        coordinate_field("y", wire::CoordField::y),
                        coordinate_field("z", wire::CoordField::z),
                        coordinate_field("b1", wire::CoordField::b1),
                        coordinate_field("b2", wire::CoordField::b2),
                        {"pad", 2, false, false, true}},
                       "per-binding tremor state: the last forwarded frame and its ingress time"));
  out.push_back(layout(kPortOfIfindexMap, MapKind::array, kIfindexLimit, "ifindex_key", {{"ifindex", 4}}, "port_value",
                       {{"valid", 4}, {"port", 4}}, "ingress interface -> switch port (deploy -i PORT@IFACE)",
                       MapFiller::deploy));
  out.push_back(layout(kIfindexOfPortMap, MapKind::array, kPortMapEntries, "port_key", {{"port", 4}}, "ifindex_value",
                       {{"ifindex", 4}}, "switch port -> egress interface, 0 = none (deploy -i PORT@IFACE)",
                       MapFiller::deploy));
  out.push_back(layout(kReasonCountMap, MapKind::percpu_array, kReasonCount, "reason_key", {{"reason", 4}},
                       "reason_value", {{"frames", 8}}, "frames per decision reason (model: Reason), per CPU",
                       MapFiller::program));
  out.push_back(layout(kScanScratchMap, MapKind::percpu_array, 1, "scratch_key", {{"index", 4}}, "scan_state",
                       {{"active", 4}, {"se", 4}, {"es", 4}, {"first_row", 4}, {"last_row", 4}, {"first_col", 4},
                        {"first_row_end_col", 4}, {"last_row_start_col", 4}, {"last_col", 4}, {"first_row_end", 4},
                        {"last_row_start", 4}, {"first_pressed", 4}, {"last_pressed", 4}},
                       "scan_fsr's working state (one per CPU)", MapFiller::program));
  return out;
}

const MapLayout& find_layout(const std::vector<MapLayout>& layouts, std::string_view name) {
  for (const auto& m : layouts)
    if (m.name == name) return m;
  throw RuntimeError(fmt::format("ebpf: no map named {}", name));
}

std::vector<MapEntry> config_map_entries(const TaskConfig& c) {
  std::vector<MapEntry> out;
  out.push_back({std::string(kSettingsMap), {{"index", 0}},
                 {{"unknown_tid_forward", c.unknown_tid == UnknownTidAction::forward ? 1 : 0}}});
  for (const auto& r : c.forwarding)
    out.push_back({std::string(kRouteMap), {{"in_port", r.in_port}}, {{"valid", 1}, {"out_port", r.out_port}}});
  std::set<std::uint16_t> port_bound;
  for (const auto& b : c.bindings)
    if (b.ingress_port) port_bound.insert(b.task_id);
  for (std::size_t i = 0; i < c.bindings.size(); ++i) {
    const TaskBinding& b = c.bindings[i];
    MapEntry e;
    if (b.ingress_port) {
      e.map = std::string(kTaskPortMap);
      e.key = {{"task_id", b.task_id}, {"port", *b.ingress_port}};
    } else {
      e.map = std::string(kTaskMap);
      e.key = {{"task_id", b.task_id}};
    }
    const bool tremor = b.kind == TaskKind::tremor_suppression, pose = b.kind == TaskKind::pose_correction;
    e.value = {{"heartbeat_ns", tremor ? static_cast<std::int64_t>(b.tremor.heartbeat_ns()) : 0},
               {"valid", 1},
               {"binding", static_cast<std::int64_t>(i)},
               {"kind", static_cast<std::int64_t>(b.kind)},
               {"threshold", tremor ? b.tremor.threshold_units : 0},
               {"force_buttons", tremor && b.tremor.force_on_button_change ? 1 : 0},
               {"fsr_threshold", pose ? b.pose.fsr_threshold : 0},
               {"grip_ok_threshold", pose ? b.pose.grip_ok_threshold : 0},
               {"clone_port", pose ? b.pose.robot_port : 0},
               {"port_bound", !b.ingress_port && port_bound.count(b.task_id) ? 1 : 0}};
    out.push_back(std::move(e));
  }
  // A task id bound only on some ports: its task_binding entry just sends the lookup on.
  for (std::uint16_t id : port_bound) {
    const bool has_plain = std::any_of(c.bindings.begin(), c.bindings.end(),
                                       [&](const TaskBinding& b) { return b.task_id == id && !b.ingress_port; });
    if (has_plain) continue;
    out.push_back({std::string(kTaskMap),
                   {{"task_id", id}},
                   {{"heartbeat_ns", 0}, {"valid", 0}, {"binding", 0}, {"kind", 0}, {"threshold", 0}, {"force_buttons", 0},
                    {"fsr_threshold", 0}, {"grip_ok_threshold", 0}, {"clone_port", 0}, {"port_bound", 1}}});
  }
  // Tremor state starts empty: deploy writes these zeros, like simple_switch_CLI's register_reset.
  for (std::size_t i = 0; i < c.bindings.size(); ++i)
    out.push_back({std::string(kTremorMap),
                   {{"binding", static_cast<std::int64_t>(i)}},
                   {{"last_ns", 0}, {"valid", 0}, {"x", 0}, {"y", 0}, {"z", 0}, {"b1", 0}, {"b2", 0}}});
  return out;
}

std::vector<MapEntry> port_map_entries(const std::vector<PortInterface>& ports) {
  std::vector<MapEntry> out;
  for (const auto& p : ports) {
    out.push_back({std::string(kPortOfIfindexMap), {{"ifindex", p.ifindex}}, {{"valid", 1}, {"port", p.port}}});
    out.push_back({std::string(kIfindexOfPortMap), {{"port", p.port}}, {{"ifindex", p.ifindex}}});
  }
  return out;
}

MapEntry pose_table_entry(const PoseEntry& e) {
  const bool correct = e.action == PoseAction::correct;
  const PoseFixed f = correct ? e.fixed : PoseFixed{};
  return {std::string(kPoseMap),
          {{"se", e.se}, {"es", e.es}, {"all_active", e.all_active ? 1 : 0}},
          {{"action", pose_action_code(e.action)},
           {"dx", f.dx},
           {"dy", f.dy},
           {"dz", f.dz},
           {"qx", f.qx},
           {"qy", f.qy},
           {"qz", f.qz},
           {"qw", f.qw}}};
}

JsonRowSource pose_table_rows(const PoseTable& table) {
  return {table.entries.size(),
          [&table](std::size_t i, std::string& out) { out += entry_json(pose_table_entry(table.entries[i])).dump(); }};
}

std::vector<std::uint8_t> encode_fields(std::span<const MapField> layout, std::span<const FieldValue> values,
                                        const std::string& where) {
  unsigned size = 0;
  for (const auto& f : layout) size = std::max(size, f.offset + f.bytes);
  std::vector<std::uint8_t> out(size, 0);
  for (const auto& v : values) {
    const auto f = std::find_if(layout.begin(), layout.end(), [&](const MapField& m) { return m.name == v.field; });
    if (f == layout.end() || f->is_lock || f->is_padding)
      throw InputError(fmt::format("{}: no field '{}' in this map", where, v.field));
    const unsigned bits = f->bytes * 8;
    const std::int64_t lo = f->is_signed ? -(std::int64_t{1} << (bits - 1)) : 0;
    const std::int64_t hi = bits >= 63 ? std::numeric_limits<std::int64_t>::max()
                                       : (f->is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1);
    if (v.value < lo || v.value > hi)
      throw InputError(fmt::format("{}: field '{}' = {} does not fit {} {}-bit", where, v.field, v.value,
                                   f->is_signed ? "signed" : "unsigned", bits));
    const auto u = static_cast<std::uint64_t>(v.value);
    for (unsigned b = 0; b < f->bytes; ++b) out[f->offset + b] = static_cast<std::uint8_t>(u >> (8 * b));  // BPF: host order
  }
  for (const auto& f : layout)
    if (!f.is_lock && !f.is_padding &&
        std::none_of(values.begin(), values.end(), [&](const FieldValue& v) { return v.field == f.name; }))
      throw InputError(fmt::format("{}: field '{}' is missing", where, f.name));
  return out;
}

std::vector<FieldValue> decode_fields(std::span<const MapField> layout, std::span<const std::uint8_t> bytes) {
  std::vector<FieldValue> out;
  for (const auto& f : layout) {
    if (f.is_lock || f.is_padding || f.offset + f.bytes > bytes.size()) continue;
    std::uint64_t u = 0;
    for (unsigned b = 0; b < f.bytes; ++b) u |= std::uint64_t{bytes[f.offset + b]} << (8 * b);
    std::int64_t v = static_cast<std::int64_t>(u);
    if (f.is_signed && f.bytes < 8 && (u >> (f.bytes * 8 - 1)) & 1) v = static_cast<std::int64_t>(u) - (std::int64_t{1} << (f.bytes * 8));
    out.push_back({f.name, v});
  }
  return out;
}

std::string render_maps_json(const TaskConfig& c, std::size_t pose_table_size) {
  OrderedJson maps = OrderedJson::array();
  for (const auto& m : map_layouts(c, pose_table_size)) {
    OrderedJson key = OrderedJson::array(), value = OrderedJson::array();
    for (const auto& f : m.key) key.push_back(field_json(f));
    for (const auto& f : m.value) value.push_back(field_json(f));
    maps.push_back({{"name", m.name},
                    {"type", std::string(map_kind_name(m.kind))},
                    {"max_entries", m.max_entries},
                    {"key_size", m.key_size},
                    {"value_size", m.value_size},
                    {"key", key},
                    {"value", value},
                    {"filled_by", std::string(map_filler_name(m.filled_by))},
                    {"description", m.description}});
  }
  OrderedJson entries = OrderedJson::array();
  for (const auto& e : config_map_entries(c)) entries.push_back(entry_json(e));
  const TaskBinding* pose = first_pose_binding(c);
  const JsonRowSource pose_rows = pose ? pose_table_rows(pose->pose.table) : JsonRowSource{};
  const JsonRowSource all{entries.size() + pose_rows.count, [&](std::size_t i, std::string& out) {
                            if (i < entries.size()) out += entries[i].dump();
                            else pose_rows.write_row(i - entries.size(), out);
                          }};
  OrderedJson out = {{"format", "edgep4.ebpf-maps/1"},
              {"program", std::string(kProgramName)},
              {"source", std::string(kProgramFile)},
              {"object", std::string(kObjectFile)},
              {"fsr_cells", c.fsr_cells},
              {"udp_port", c.udp_port},
              {"maps", maps},
              {"entries", json_row_placeholder(0)}};
  return dump_json_rows(out, {all}) + "\n";
}

nlohmann::json ebpf_template_data(const TaskConfig& c, std::size_t pose_table_size) {
  nlohmann::json maps = nlohmann::json::array();
  for (const auto& m : map_layouts(c, pose_table_size)) {
    auto fields = [](const std::vector<MapField>& fs) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& f : fs)
        list.push_back({{"name", f.name}, {"c_type", c_type(f)}, {"offset", f.offset}, {"bytes", f.bytes}});
      return list;
    };
    maps.push_back({{"name", m.name},
                    {"bpf_type", std::string(map_kind_bpf_type(m.kind))},
                    {"max_entries", m.max_entries},
                    {"key_type", m.key_type},
                    {"key_c_type", m.kind == MapKind::hash ? "struct " + m.key_type : std::string("__u32")},
                    {"array_key", m.kind != MapKind::hash},
                    {"value_type", m.value_type},
                    {"key_fields", fields(m.key)},
                    {"value_fields", fields(m.value)},
                    {"key_size", m.key_size},
                    {"value_size", m.value_size},
                    {"description", m.description},
                    // binding_value serves two maps: declared once.
                    {"declare_value", m.name != kTaskPortMap}});
  }
  nlohmann::json reasons = nlohmann::json::array();
  for (std::size_t r = 0; r < kReasonCount; ++r) {
    const auto reason = static_cast<Reason>(r);
    reasons.push_back({{"name", reason == Reason::not_edgep4 ? std::string("not_edgep4")
                                                             : std::string(reason_name(reason, FrameStatus::ok))},
                       {"value", r}});
  }
  nlohmann::json actions = nlohmann::json::array();
  for (PoseAction a : {PoseAction::correct, PoseAction::grip_ok, PoseAction::no_tool})
    actions.push_back({{"name", std::string(pose_action_name(a))}, {"value", pose_action_code(a)}});
  const unsigned columns = fsr_columns(c);
  using namespace wire;
  // The IPv4 fragment test reads the 16-bit word that holds flag_mf and frag_offset.
  const unsigned fragment_word_bit = field_bit_offset(Ipv4Field::flag_reserved);
  const unsigned mf_bit = field_bit_offset(Ipv4Field::flag_mf) - fragment_word_bit;
  const nlohmann::json carrier = {
      {"ether_type", field_offset(EthernetField::ether_type)},
      {"vlan_ether_type", field_bit_offset(VlanField::ether_type) / 8},
      // The first byte of an IPv4 header without options: version and IHL.
      {"ipv4_version_ihl", fmt::format("0x{:02X}", (unsigned{kIpv4Version} << field_bits(Ipv4Field::ihl)) |
                                                       (kIpv4MinHeaderBytes / kIpv4HeaderWordBytes))},
      {"ipv4_total_len", field_offset(Ipv4Field::total_len)},
      {"ipv4_fragment_word", fragment_word_bit / 8},
      {"ipv4_fragment_mask", fmt::format("0x{:04X}", (1u << (16 - mf_bit)) - 1)},
      {"ipv4_protocol", field_offset(Ipv4Field::protocol)},
      {"ipv4_checksum", field_offset(Ipv4Field::hdr_checksum)},
      {"udp_dst_port", field_offset(UdpField::dst_port)},
      {"udp_length", field_offset(UdpField::length)},
      {"udp_checksum", field_offset(UdpField::checksum)},
  };
  const HeaderLayout coordinate = coordinate_metadata_layout(c.fsr_cells);
  return {{"maps", maps},
          {"reasons", reasons},
          {"pose_actions", actions},
          {"program_name", std::string(kProgramName)},
          {"program_file", std::string(kProgramFile)},
          {"object_file", std::string(kObjectFile)},
          {"clock_name", std::string(telemetry_clock_name(kClock))},
          {"clock_value", static_cast<unsigned>(kClock)},
          {"clock_shift", kTelemetryClockShift},
          {"fsr_columns", columns},
          {"first_fsr_field", coordinate.fields[kCoordinateFixedFields.size()].name},
          {"carrier", carrier}};
}

}  // namespace edgep4::ebpf
