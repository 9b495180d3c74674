#pragma once
// Names that appear in generated P4, in control-plane configs (RTE user_config.json,
// BMv2 runtime.json, simple_switch_CLI commands) and in read-back during deploy. They are
// spelled here once; templates receive them as variables.
#include <optional>
#include <string>
#include <string_view>

namespace edgep4::p4names {

// v1model control instances; RTE prefixes tables and actions with "<control>::".
inline constexpr std::string_view kIngressControl = "ingress";
inline constexpr std::string_view kEgressControl = "egress";

// Header and metadata instances as they appear in P4 (`hdr.<x>`, `meta.<x>`).
inline constexpr std::string_view kCoordinateHeader = "coordinate_metadata";
inline constexpr std::string_view kTelemetryHeader = "telemetry";
inline constexpr std::string_view kMetadataStruct = "meta";

// Pose-correction table (key: the FSR scan result).
inline constexpr std::string_view kPoseTable = "pose_correction_table";
inline constexpr std::string_view kPoseKeySe = "se";                  // first active cell
inline constexpr std::string_view kPoseKeyEs = "es";                  // last active cell
inline constexpr std::string_view kPoseKeyAllActive = "all_active";   // 1 when every cell is active
inline constexpr std::string_view kActionPoseCorrect = "pose_correct";
inline constexpr std::string_view kActionPoseGripOk = "pose_grip_ok";
inline constexpr std::string_view kActionPoseNoTool = "pose_no_tool";
inline constexpr std::string_view kActionPoseNone = "pose_none";      // default: forward only
// Keys of pose_correction_table, in declaration order (the order simple_switch_CLI expects).
inline constexpr std::string_view kPoseKeys[] = {kPoseKeySe, kPoseKeyEs, kPoseKeyAllActive};
// Parameters of pose_correct, in declaration order.
inline constexpr std::string_view kPoseParams[] = {"dx", "dy", "dz", "qx", "qy", "qz", "qw"};

// Task bindings (render): the 14-bit task id, optionally with the ingress port, selects
// the task. The (task id, port) table is applied first; on a miss the task-id table.
inline constexpr std::string_view kTaskPortTable = "task_binding_port";
inline constexpr std::string_view kTaskTable = "task_binding";
inline constexpr std::string_view kTaskKeyTaskId = "task_id";                           // user metadata
inline constexpr std::string_view kIngressPortField = "standard_metadata.ingress_port";  // both control planes
inline constexpr std::string_view kActionBindForward = "bind_forward";
inline constexpr std::string_view kActionBindTremor = "bind_tremor";
inline constexpr std::string_view kActionBindPose = "bind_pose";
inline constexpr std::string_view kActionUnknownForward = "unknown_tid_forward";  // default of task_binding
inline constexpr std::string_view kActionUnknownDrop = "unknown_tid_drop";
// Parameters, in declaration order.
inline constexpr std::string_view kBindForwardParams[] = {"binding"};
inline constexpr std::string_view kBindTremorParams[] = {"binding", "threshold", "force_buttons", "heartbeat"};
inline constexpr std::string_view kBindPoseParams[] = {"binding", "fsr_threshold", "grip_ok_threshold", "clone_session"};
// Agilio's bind_pose takes the first three only: on the NFP a clone goes to the port in its
// clone_spec (bit 31 set), not to a session, and SDK 6.0.1's code generator takes that spec
// from an action parameter or a constant only (docs/agilio-sdk.md row 1). So the clone is
// made by clone_to_robot(clone_spec) in clone_table, one rule per pose binding keyed by it.
inline constexpr std::size_t kBindPoseAgilioParams = 3;
inline constexpr std::string_view kCloneTable = "clone_table";
inline constexpr std::string_view kCloneKeyBinding = "pose_binding";  // user metadata
inline constexpr std::string_view kActionCloneToRobot = "clone_to_robot";
inline constexpr std::string_view kCloneToRobotParams[] = {"clone_spec"};
inline constexpr std::uint32_t kNfpCloneToPort = 0x80000000u;  // clone_spec bit 31: to the port in the low bits

// Static forwarding: ingress port -> egress port; no rule drops the frame.
inline constexpr std::string_view kRouteTable = "route";
inline constexpr std::string_view kActionRouteTo = "route_to";
inline constexpr std::string_view kActionNoRoute = "no_route";
inline constexpr std::string_view kRouteToParams[] = {"port"};

// Per-binding tremor-suppression registers (index = binding): the last forwarded frame.
inline constexpr std::string_view kRegTremorValid = "tremor_valid";
inline constexpr std::string_view kRegTremorX = "tremor_x";
inline constexpr std::string_view kRegTremorY = "tremor_y";
inline constexpr std::string_view kRegTremorZ = "tremor_z";
inline constexpr std::string_view kRegTremorB1 = "tremor_b1";
inline constexpr std::string_view kRegTremorB2 = "tremor_b2";
inline constexpr std::string_view kRegTremorLastTs = "tremor_last_ts";    // BMv2: 48-bit microseconds
inline constexpr std::string_view kRegTremorLastSec = "tremor_last_sec";  // Agilio: MAC clock seconds
inline constexpr std::string_view kRegTremorLastNs = "tremor_last_ns";    // Agilio: MAC clock nanoseconds

// Agilio clone check (deploy reads them after the load; p4/README.md): how often pose_correct
// called clone() since the load, and what egress saw of the clones.
inline constexpr std::string_view kRegCloneRequested = "clone_requested";  // [0] clone() calls
inline constexpr std::string_view kRegCloneSeen = "clone_seen";  // [0] I2E clones in egress, [1] 0x100 | last instance_type != 0
inline constexpr unsigned kCloneSeenMarker = 0x100;             // set in clone_seen[1] once written

// Qualified names as each control plane spells them.
// RTE (user_config.json, rtecli): "ingress::pose_correction_table".
inline std::string rte_qualified(std::string_view control, std::string_view name) {
  return std::string(control) + "::" + std::string(name);
}
// BMv2 (runtime JSON, simple_switch_CLI): "ingress.pose_correction_table".
inline std::string bmv2_qualified(std::string_view control, std::string_view name) {
  return std::string(control) + "." + std::string(name);
}
// A user-metadata field as a match key. BMv2 uses the P4 expression ("meta.se").
inline std::string bmv2_metadata_field(std::string_view field) {
  return std::string(kMetadataStruct) + "." + std::string(field);
}
// A user-metadata field as a match key in user_config.json, as render and gen-table write it:
// "scalars.metadata@field". This is our logical spelling; the SDK decides the real one at
// build time ("scalars.metadata@f", "scalars.metadata_t@f", "ingress::scalars.metadata@f"
// in public builds), and deploy rewrites each key to the field the build's
// pif_design.json lists (lib/deploy/rte_design.h) before anything is loaded.
inline constexpr std::string_view kRteMetadataPrefix = "scalars.metadata@";
inline std::string rte_metadata_field(std::string_view field) { return std::string(kRteMetadataPrefix) + std::string(field); }
// The field of a logical metadata key ("se" for "scalars.metadata@se"); nullopt for any other key.
inline std::optional<std::string> rte_metadata_field_name(std::string_view key) {
  if (key.substr(0, kRteMetadataPrefix.size()) != kRteMetadataPrefix || key.size() == kRteMetadataPrefix.size())
    return std::nullopt;
  return std::string(key.substr(kRteMetadataPrefix.size()));
}

}  // namespace edgep4::p4names
