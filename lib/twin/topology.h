#pragma once
// The twin's topology file (docs/twin.md): the paper's testbed as one chain
//
//   operator host --[operator link]-- Edge Switch 1 --[network link]-- Edge Switch 2 --[robot link]-- robot host
//
// Each switch is a tasks file (its "ports" say which port faces which side); each link is a
// full-duplex cable with one-way delay, jitter, loss and bandwidth; the hosts say what they
// send and how they react. Everything is validated at load time, errors name file, field
// and value.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "synth.h"
#include "task_config.h"

namespace edgep4 {

enum class JitterKind { none, normal, uniform, exponential };
std::string_view jitter_kind_name(JitterKind k);

struct LinkSpec {
  std::string name;             // "operator", "network", "robot"
  double delay_us = 0;          // one-way propagation and forwarding delay
  JitterKind jitter = JitterKind::none;
  double jitter_us = 0;         // normal: sigma; uniform: half-width; exponential: mean
  double loss = 0;              // probability that a frame is lost, each direction
  double bandwidth_mbps = 0;    // 0 = no serialisation delay
};

enum class GripState { straight, tilted, empty, open };
std::string_view grip_state_name(GripState g);

struct GripPose {
  GripState state = GripState::straight;
  double tilt_deg = 0;   // tilted: tool axis against the array's column axis
  double offset_mm = 0;  // tilted: tool axis shifted along the rows
};

struct TiltEvent {
  double at_s = 0;
  GripPose grip;
};

struct OperatorBaseline {
  double reaction_ms = 0;  // from seeing a bad grip in the feedback to sending the correction
  double retry_ms = 1000;  // a bad grip still reported this long after a correction is corrected again
};

struct OperatorHostSpec {
  std::optional<OperatorTraceOptions> trace;  // synth operator ...
  std::filesystem::path capture;               // ... or a capture of commands, re-timed to start at 0
  std::optional<OperatorBaseline> baseline;
};

struct RobotHostSpec {
  double feedback_hz = 1000;
  std::uint16_t tid = 2;           // of its feedback; a frame with this task id arriving is a correction
  double jitter_us = 20;           // sender timing jitter (sigma)
  double regrip_ms = 0;            // from a correction received to the tool sitting straight
  GripPose initial;                // straight unless said otherwise
  std::vector<TiltEvent> events;   // ascending at_s
  GripTraceOptions contact;        // contact model; geometry from Edge Switch 2's pose table
};

struct Topology {
  std::string source;
  std::string description;
  double seconds = 5;
  std::uint64_t seed = 1;
  TaskConfig edge1, edge2;  // operator side, robot side
  LinkSpec operator_link, network_link, robot_link;
  OperatorHostSpec operator_host;
  RobotHostSpec robot_host;
  // Edge Switch 2's pose binding for the robot's feedback (the robot's geometry and, for the
  // operator baseline, the correction the operator computes).
  std::size_t pose_binding = 0;
};

// Paths in the file (tasks files, capture) are relative to the topology file's directory.
Topology load_topology(const std::filesystem::path& file);
Topology parse_topology(const std::string& text, const std::string& name, const std::filesystem::path& base_dir);

}  // namespace edgep4
