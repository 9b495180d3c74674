// Conformance: the rendered BMv2 program in simple_switch against the reference model, on
// the same input captures. Per egress port, frame by frame: the same count, the same
// order, every byte equal except the telemetry timestamps and clock nibble (BMv2 states
// microseconds; egress >= ingress is checked instead). A difference is a defect of the
// template or of the model: the comparison is not loosened for it.
//
// Each test is one simple_switch run over several scenarios at once. The scenarios of one
// run use separate bindings (their own tremor state) and arrive on one ingress port per
// direction; the tasks files route the directions and the clones to disjoint egress ports,
// so every egress port's order is defined although BMv2 reads its inputs concurrently.
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bmv2_files.h"
#include "frame_compare.h"
#include "p4_tools.h"
#include "pcap_io.h"
#include "pose_table.h"
#include "target_workspace.h"
#include "conformance_traffic.h"
#include "model_run.h"
#include "traffic.h"

namespace edgep4::testing {
namespace {

namespace fs = std::filesystem;

struct Bmv2Program {
  fs::path json, commands;
};

// render --target bmv2 and p4c-bm2-ss, in the workspace.
Bmv2Program build_bmv2(const TargetWorkspace& ws, const fs::path& p4c) {
  const fs::path out = ws / "rendered";
  const auto r = run_edgep4({"render", "--tasks", ws.tasks().string(), "--target", "bmv2", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  SystemProcessRunner runner;
  ProcessRequest build;
  build.argv = {p4c.string(), "--p4v", "16", "-o", (ws / "main.json").string(), (out / "main.p4").string()};
  const auto b = runner.run(build);
  EXPECT_TRUE(b.ok()) << b.out << b.err;
  return {ws / "main.json", out / "commands.txt"};
}

Bmv2Run run_switch(const TargetWorkspace& ws, const Bmv2Tools& tools, const Bmv2Program& program,
                   const std::map<unsigned, fs::path>& inputs, const ModelRun& model) {
  std::set<unsigned> ports;
  std::map<unsigned, std::size_t> expected;
  for (const auto& [port, frames] : model.out) ports.insert(port), expected[port] = frames.size();
  auto run = run_bmv2_files(tools, program.json, program.commands, inputs, ports, expected, ws / "bmv2");
  EXPECT_EQ(run.problem, "") << run.log;
  return run;
}

void expect_same_output(const ModelRun& model, const Bmv2Run& run, unsigned fsr_cells, std::uint16_t udp_port) {
  DecodeOptions options;
  options.udp_ports = {udp_port};
  options.fsr_cells = fsr_cells;
  expect_ports_match(model.out, run.out, options, wire::TelemetryClockKind::bmv2_us, "BMv2");
}

#define EDGEP4_REQUIRE_BMV2_TOOLS(TOOLS, P4C)                       \
  EDGEP4_REQUIRE_P4_TOOL(P4C, "p4c-bm2-ss");                        \
  EDGEP4_REQUIRE_P4_TOOL(TOOLS##_switch, "simple_switch");          \
  EDGEP4_REQUIRE_P4_TOOL(TOOLS##_cli, "simple_switch_CLI");         \
  const Bmv2Tools TOOLS{TOOLS##_switch, TOOLS##_cli}

// Operator commands (port 0 -> 1) and robot feedback (port 1 -> 0, clones -> 2) in one
// switch: tremor suppression over the three tasks and five thresholds, button changes,
// int16 extremes; pose correction over tilted grips, correct and empty grips and every
// key of the table at saturating positions; port-specific bindings from both sides;
// unknown TIDs forwarded; frames that are not EdgeP4; frames already carrying telemetry.
TEST(Bmv2Conformance, OperatorAndRobotTraffic) {
  EDGEP4_REQUIRE_BMV2_TOOLS(tools, p4c);
  TargetWorkspace ws("tests/data/target/operator-robot.json");
  const auto program = build_bmv2(ws, p4c);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const unsigned cells = 15;

  Traffic op(cells, wire::kDefaultUdpPort, ws / "."), robot(cells, wire::kDefaultUdpPort, ws / ".");
  operator_robot_traffic(ws, op, robot);
  op.write(ws / "operator.pcap");
  robot.write(ws / "robot.pcap");
  const std::map<unsigned, fs::path> inputs = {{0, ws / "operator.pcap"}, {1, ws / "robot.pcap"}};
  const auto model = simulate(ws, inputs, "sim");
  const auto run = run_switch(ws, tools, program, inputs, model);
  expect_same_output(model, run, cells, wire::kDefaultUdpPort);
  const auto& c = model;
  expect_reasons(c, {"first_packet", "moved", "buttons_changed", "below_threshold", "unknown_tid", "forward_task",
                     "correct", "correct_saturated", "grip_ok", "grip_uncertain", "no_tool", "no_contact", "not_ipv4", "not_udp",
                     "wrong_port", "short_payload", "bad_payload_length", "ipv4_fragment", "bad_udp_length",
                     "bad_ipv4_header", "truncated_ethernet", "ipv4_options"});
  std::cout << "[ conformance ] operator " << op.size() << " + robot " << robot.size() << " frames in, "
            << c.frames_out << " out; BMv2 took " << run.seconds << " s\n";
}

// A 4x4 array on UDP port 20000 with ports 2, 5 and 7: the compiled-in numbers differ
// from the examples'. Unknown TIDs are dropped here.
TEST(Bmv2Conformance, Grid4x4OnAnotherUdpPortAndPorts) {
  EDGEP4_REQUIRE_BMV2_TOOLS(tools, p4c);
  TargetWorkspace ws("tests/data/target/grid-4x4.json");
  const auto program = build_bmv2(ws, p4c);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const unsigned cells = 16;
  const std::uint16_t udp = 20000;

  Traffic op(cells, udp, ws / "."), robot(cells, udp, ws / ".");
  grid_4x4_traffic(ws, op, robot);
  op.write(ws / "operator.pcap");
  robot.write(ws / "robot.pcap");
  const std::map<unsigned, fs::path> inputs = {{2, ws / "operator.pcap"}, {5, ws / "robot.pcap"}};
  const auto model = simulate(ws, inputs, "sim");
  const auto run = run_switch(ws, tools, program, inputs, model);
  expect_same_output(model, run, cells, udp);
  expect_reasons(model, {"first_packet", "moved", "buttons_changed", "below_threshold", "unknown_tid", "forward_task",
                         "correct", "correct_saturated", "grip_ok", "no_tool", "no_contact", "wrong_port"});
}

// Heartbeat: BMv2 takes frames in at its own pace, so the capture's timestamps mean
// nothing to it. A held position (TID 1: only the first frame and heartbeats pass) is
// interleaved with a forward task (TID 2) whose telemetry shows when BMv2 took in each of
// its frames; every TID 1 frame came in between its two neighbours. The input is then
// stamped with BMv2's clock (a forwarded frame: its own ingress time; a dropped one: its
// predecessor's, the earliest it can have had) and the model must reproduce every frame
// BMv2 sent from those times.
TEST(Bmv2Conformance, HeartbeatOnTheSwitchClock) {
  EDGEP4_REQUIRE_BMV2_TOOLS(tools, p4c);
  TargetWorkspace ws("tests/data/target/heartbeat.json");
  const auto program = build_bmv2(ws, p4c);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::size_t pairs = 3000;
  Traffic t(15, wire::kDefaultUdpPort, ws / ".");
  for (std::size_t i = 0; i < pairs; ++i) {
    CoordinateMetadata held = t.coords(1);
    held.x = 1000, held.y = -2000, held.z = static_cast<std::int16_t>(i % 7);  // moves of < 2 mm
    t.edgep4(held);
    t.edgep4(t.coords(2));
  }
  t.write(ws / "in.pcap");
  const std::map<unsigned, fs::path> inputs = {{0, ws / "in.pcap"}};
  ModelRun ports_only;
  ports_only.out[1] = std::vector<Frame>(pairs);  // at least every TID 2 frame
  const auto run = run_switch(ws, tools, program, inputs, ports_only);
  ASSERT_EQ(run.problem, "");

  DecodeOptions options;
  struct Seen {
    std::uint64_t ingress_us;
    std::uint16_t flags;
  };
  std::map<std::uint16_t, Seen> by_sid;  // the switch's frames by SID (all SIDs distinct)
  for (const auto& f : run.out.at(1)) {
    DecodedFrame d;
    ASSERT_EQ(decode_edgep4_frame(f, options, d), FrameStatus::ok);
    ASSERT_TRUE(d.has_telemetry);
    by_sid[d.coordinates.sid] = {d.telemetry.ingress_ts, d.telemetry.flags};
  }
  const auto& in = t.frames();
  std::vector<std::uint64_t> stamp_us(in.size());
  // Every time BMv2 reported, in input order, never goes back; a dropped held frame gets
  // the time of the frame before it.
  std::uint64_t previous = 0;
  std::size_t heartbeats = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    DecodedFrame d;
    ASSERT_EQ(decode_edgep4_frame(in[i], options, d), FrameStatus::ok);
    const auto seen = by_sid.find(d.coordinates.sid);
    if (seen == by_sid.end()) {
      ASSERT_EQ(d.coordinates.tid, 1) << "BMv2 did not forward frame " << i << " (a forward task)";
      stamp_us[i] = previous;
      continue;
    }
    stamp_us[i] = seen->second.ingress_us;
    EXPECT_GE(stamp_us[i], previous) << "frame " << i << " has an earlier BMv2 ingress time than frame " << i - 1;
    previous = stamp_us[i];
    if (seen->second.flags & wire::kFlagForcedHeartbeat) ++heartbeats;
  }
  EXPECT_GT(heartbeats, 10u) << "too few heartbeats to check the rule";
  {
    PcapWriter w(ws / "stamped.pcap");
    for (std::size_t i = 0; i < in.size(); ++i) w.write(stamp_us[i] * 1000, in[i]);
    w.commit();
  }
  const auto model = simulate(ws, {{0, ws / "stamped.pcap"}}, "sim");
  expect_same_output(model, run, 15, wire::kDefaultUdpPort);
  expect_reasons(model, {"first_packet", "heartbeat", "below_threshold", "forward_task"});
  std::cout << "[ heartbeat ] " << heartbeats << " heartbeats in " << pairs << " held frames; BMv2 took " << run.seconds
            << " s\n";
}

}  // namespace
}  // namespace edgep4::testing
