#pragma once
// The closed-loop twin (docs/twin.md): the operator host, Edge Switch 1, the network,
// Edge Switch 2 and the robot host in one discrete-event run. Every switch hop is the
// reference model (SwitchModel), every cable a LinkDirection pair, so a run is deterministic
// for the topology's seed. A topology runs in up to three variants from the same seed:
//   edge               the switches as their tasks files say (pose correction at the robot's edge)
//   no_suppression     Edge Switch 1's tremor bindings forward everything (the network load without it)
//   operator_baseline  Edge Switch 2's pose bindings forward; the operator host corrects (only when
//                      the topology asks for it)
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "latency_histogram.h"
#include "topology.h"

namespace edgep4 {

enum class TwinVariant { edge, no_suppression, operator_baseline };
std::string_view twin_variant_name(TwinVariant v);

struct LinkCounts {
  std::uint64_t frames = 0;  // put on the link
  std::uint64_t bytes = 0;   // their captured bytes plus FCS, as analyze and simulate count
  std::uint64_t lost = 0;         // random loss and queue drops
  std::uint64_t queue_drops = 0;  // of those: the frame would have waited more than kMaxQueueNs
  std::uint64_t commands = 0, command_bytes = 0;  // the operator's commands among them
};
enum LinkDirectionIndex { kTowardRobot = 0, kTowardOperator = 1 };
struct LinkReport {
  std::string name;
  std::array<LinkCounts, 2> directions;  // [kTowardRobot], [kTowardOperator]
};

struct EventOutcome {
  TiltEvent event;
  // First correction the robot received after the event while the event's grip still held,
  // the tool straight again (regrip done), and the first feedback at the operator saying the
  // grip is bad (edge: the switch's status bits; baseline: the operator's own scan).
  std::optional<std::uint64_t> corrected_ns, straight_ns, operator_told_ns;  // since the event
};

struct TwinRun {
  TwinVariant variant = TwinVariant::edge;
  std::array<LinkReport, 3> links;  // operator, network, robot
  std::uint64_t commands_sent = 0, commands_received = 0;
  std::uint64_t feedback_sent = 0, feedback_received = 0;
  std::uint64_t corrections_received = 0;   // by the robot: clones and operator corrections
  std::uint64_t corrections_applied = 0;    // that found the tool crooked and straightened it
  std::uint64_t operator_corrections_sent = 0;
  std::uint64_t unconnected_port_frames = 0;  // a switch sent a frame to a port with no link
  // Frames a switch dropped, by reason (edge1, edge2); below_threshold (tremor) is left out.
  std::array<std::map<std::string, std::uint64_t>, 2> switch_drops;
  std::uint64_t in_flight_at_end = 0;
  // Feedback sent -> pose-correction clone received at the robot host, same SID: what
  // analyze's loop report measures on host-robot.pcap.
  std::uint64_t loop_matched = 0, clones_without_feedback = 0;
  LogLinearHistogram loop_ns;
  // Feedback sent -> the operator's correction for it received (operator baseline).
  LogLinearHistogram operator_loop_ns;
  std::vector<EventOutcome> events;
  // Timeline: the tool's tilt (deg; NaN while no tool is held) at each change; per bin of
  // kTimelineBinNs, the corrections that reached the robot and the commands entering the
  // network link.
  std::vector<std::pair<double, double>> tilt_deg;
  std::vector<std::uint64_t> corrections_per_bin;
  std::vector<std::uint64_t> network_commands_per_bin;
};

struct TwinResult {
  std::vector<TwinRun> runs;  // edge, no_suppression, then operator_baseline when asked for
  const TwinRun* find(TwinVariant v) const;
};

inline constexpr std::uint64_t kTimelineBinNs = 10'000'000;

// Runs every variant. With `out_dir`, writes each variant's captures into it as
// <variant>-host-operator.pcap, <variant>-host-robot.pcap (what a capture on that host's NIC
// sees: sent frames at their send time, received ones at arrival) and
// <variant>-link-<name>.pcap (every frame put on the link, either way, at its send time, lost
// ones included); the caller commits the directory.
class OutputDirectory;
TwinResult run_twin(const Topology& topology, OutputDirectory* out_dir);

}  // namespace edgep4
