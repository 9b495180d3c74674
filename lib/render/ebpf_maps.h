#pragma once
// The eBPF target's maps: one description of every map's key and value layout, from which
// render writes the C structs of edgep4.bpf.c (with _Static_asserts that clang checks) and
// the self-describing control-plane file maps.json, and from which deploy and task encode
// entries. Nothing else spells a map's layout.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "json_rows.h"
#include "task_config.h"
#include "wire_format.h"

namespace edgep4::ebpf {

enum class MapKind { hash, array, percpu_array };
std::string_view map_kind_name(MapKind k);      // "hash", "array", "percpu_array"
std::string_view map_kind_bpf_type(MapKind k);  // "BPF_MAP_TYPE_HASH", ...

// Who writes a map's entries: maps.json's entries (render), deploy (the port maps, from its
// -i PORT=IFACE), or only the program itself (counters, scratch).
enum class MapFiller { maps_json, deploy, program };
std::string_view map_filler_name(MapFiller f);  // "maps.json", "deploy", "program"

struct MapField {
  std::string name;
  unsigned offset = 0;  // bytes from the start of the struct
  unsigned bytes = 0;   // 1, 2, 4 or 8; 4 for the spin lock
  bool is_signed = false;
  bool is_lock = false;  // struct bpf_spin_lock: never written by the control plane
  bool is_padding = false;
};

struct MapLayout {
  std::string name;  // the map's name in the object and its pin (<= 15 characters: BPF_OBJ_NAME_LEN)
  MapKind kind = MapKind::hash;
  std::size_t max_entries = 0;
  std::string key_type, value_type;  // C struct names
  std::vector<MapField> key, value;
  unsigned key_size = 0, value_size = 0;
  std::string description;
  MapFiller filled_by = MapFiller::maps_json;
};

// Map names, spelled once.
inline constexpr std::string_view kRouteMap = "route";
inline constexpr std::string_view kTaskMap = "task_binding";
inline constexpr std::string_view kTaskPortMap = "task_bind_port";
inline constexpr std::string_view kPoseMap = "pose_table";
inline constexpr std::string_view kTremorMap = "tremor_state";
inline constexpr std::string_view kSettingsMap = "settings";
inline constexpr std::string_view kPortOfIfindexMap = "port_of_ifindex";
inline constexpr std::string_view kIfindexOfPortMap = "ifindex_of_port";
inline constexpr std::string_view kReasonCountMap = "reason_count";
inline constexpr std::string_view kScanScratchMap = "scan_scratch";

// Interfaces are found by ifindex in an array of this size: deploy refuses an interface whose
// ifindex is not below it (a host that made and removed 65 536 interfaces since boot).
inline constexpr std::size_t kIfindexLimit = 65536;

// The program's section and function name (tc classifier, attached at clsact ingress).
inline constexpr std::string_view kProgramName = "edgep4_ingress";
inline constexpr std::string_view kProgramFile = "edgep4.bpf.c";
inline constexpr std::string_view kObjectFile = "edgep4.bpf.o";
inline constexpr std::string_view kMapsFile = "maps.json";

// The clock the program stamps: bpf_ktime_get_ns(), CLOCK_MONOTONIC nanoseconds.
inline constexpr wire::TelemetryClockKind kClock = wire::TelemetryClockKind::linux_mono;

// Every map of the program for this configuration (the pose table sized `pose_table_size`).
std::vector<MapLayout> map_layouts(const TaskConfig& config, std::size_t pose_table_size);
const MapLayout& find_layout(const std::vector<MapLayout>& layouts, std::string_view name);

// One entry: field name -> value, in the layout's field order (padding and locks omitted).
struct FieldValue {
  std::string field;
  std::int64_t value = 0;
};
struct MapEntry {
  std::string map;
  std::vector<FieldValue> key, value;
};

// The entries maps.json holds for `config`, without the pose table's (pose_table_rows) and
// without the port maps (deploy's). Settings first, then routes, bindings, tremor state.
std::vector<MapEntry> config_map_entries(const TaskConfig& config);
// The port maps for switch ports on interfaces: {port, ifindex} pairs (deploy's -i PORT@IFACE).
struct PortInterface {
  std::uint16_t port = 0;
  std::uint32_t ifindex = 0;
};
std::vector<MapEntry> port_map_entries(const std::vector<PortInterface>& ports);
// The pose table's entries, for map `pose_table`, written as rows.
JsonRowSource pose_table_rows(const PoseTable& table);
MapEntry pose_table_entry(const PoseEntry& e);

// Bytes of a key or value; InputError (naming `where`) for a field the layout lacks, a missing
// field or a value out of its range.
std::vector<std::uint8_t> encode_fields(std::span<const MapField> layout, std::span<const FieldValue> values,
                                        const std::string& where);
std::vector<FieldValue> decode_fields(std::span<const MapField> layout, std::span<const std::uint8_t> bytes);

// maps.json: {"format", "program", "object", "maps": [layouts], "entries": [...]}.
std::string render_maps_json(const TaskConfig& config, std::size_t pose_table_size);

// Template data: "ebpf": {"maps": [...], ...} for edgep4.bpf.c.
nlohmann::json ebpf_template_data(const TaskConfig& config, std::size_t pose_table_size);

}  // namespace edgep4::ebpf
