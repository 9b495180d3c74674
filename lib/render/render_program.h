#pragma once
// Template data for the generated data plane (main.p4, plugin.c): names from p4_names.h,
// constants from wire_format.h, sizes from the task configuration, and the few places
// where the two targets differ (port width, drop call, clock, clone primitive).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "task_config.h"

namespace edgep4 {

enum class RenderTarget { agilio, bmv2, ebpf };
std::string_view render_target_name(RenderTarget t);  // "agilio", "bmv2", "ebpf"
std::optional<RenderTarget> parse_render_target(std::string_view name);

// One clone session per distinct robot port of the pose-correction bindings, numbered
// from kFirstCloneSession in port order.
inline constexpr std::uint32_t kFirstCloneSession = 100;
struct CloneSession {
  std::uint32_t id;
  std::uint16_t port;
};
std::vector<CloneSession> clone_sessions(const TaskConfig& config);
std::uint32_t clone_session_for_port(const std::vector<CloneSession>& sessions, std::uint16_t port);

// The control-plane unit of bind_tremor's heartbeat parameter (both targets).
inline constexpr std::uint32_t kHeartbeatUnitsPerMs = 1000;  // microseconds

// How many entries the target's pose_correction_table can hold, and where that number comes
// from (docs/render.md, "Table memory"):
//   agilio  65 535: the NFP's classifier (DCFL) numbers a table's rules with 16 bits
//           (Netronome SDK 6.0.1 dcfl.h: DCFL_MAX_LABEL 0xFFFF, rule_id : 16);
//   bmv2    16 777 215: BMv2 caps every table at 0xFFFFFF entries (bm_sim/match_units.cpp,
//           MAX_TABLE_SIZE) and refuses an entry beyond the P4 `size` with TABLE_FULL.
// `override_entries` (render --pose-table-capacity) replaces the default, for a build whose
// tables are smaller (pif_design.json max_entries) or an SDK that allows more.
inline constexpr std::size_t kAgilioTableMaxEntries = 0xFFFF;
inline constexpr std::size_t kBmv2TableMaxEntries = 0xFFFFFF;
//   ebpf    16 777 215: a BPF hash map takes any 32-bit max_entries (kernel memory is the
//           limit); render sizes the map to the table and caps it as BMv2 does.
inline constexpr std::size_t kEbpfTableMaxEntries = 0xFFFFFF;
struct PoseTableCapacity {
  std::size_t entries = 0;
  std::string source;  // "..." for messages and the manifest
};
PoseTableCapacity pose_table_capacity(RenderTarget target, std::optional<std::size_t> override_entries = std::nullopt);

// What the program's pose table needs: C(N, 2) + 1 entries for N cells (every pair se < es and
// the all-active entry), a 33-bit exact key (se and es bit<16>, all_active bit<1>) and 112 bits of
// action data (pose_correct's seven bit<16> parameters); `p4_size` is main.p4's `size =`:
// N x N (headroom), at most the capacity, at least the entries.
struct PoseTableFootprint {
  std::size_t entries = 0;
  unsigned key_bits = 0;
  unsigned action_data_bits = 0;
  std::size_t p4_size = 0;
};
PoseTableFootprint pose_table_footprint(unsigned fsr_cells, const PoseTableCapacity& capacity);

// Checks what render needs beyond load_tasks' validation (InputError naming the field):
// names usable in generated code, ports that fit the target's port width, at most one
// pose table (the P4 program has one pose_correction_table), and that it fits the target's
// table (`capacity`, default pose_table_capacity(target)).
void check_renderable(const TaskConfig& config, RenderTarget target,
                      std::optional<std::size_t> pose_table_capacity_override = std::nullopt);

// Everything main.p4 and plugin.c templates use besides wire_template_data().
nlohmann::json program_template_data(const TaskConfig& config, RenderTarget target,
                                     std::optional<std::size_t> pose_table_capacity_override = std::nullopt);

// The first pose-correction binding (the one whose table the program holds), or nullptr.
const TaskBinding* first_pose_binding(const TaskConfig& config);
// The FSR array's row length: the pose table's geometry, one row without a pose binding.
unsigned fsr_columns(const TaskConfig& config);

// Adds each FSR cell's row and column (from the pose table's geometry; one row without a
// pose binding) to wire_template_data()'s "fsr" list: the unrolled scan compares them as
// constants (rules::scan_fsr's end-row logic).
void add_fsr_cell_positions(nlohmann::json& data, const TaskConfig& config);

}  // namespace edgep4
