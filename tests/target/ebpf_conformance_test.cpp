// Conformance of the eBPF target: the rendered edgep4.bpf.c, compiled with clang and loaded
// into this kernel, against the reference model on the conformance scenarios the BMv2 test
// runs (conformance_traffic.h). Frame by frame in simulate's merged order, through
// BPF_PROG_TEST_RUN: the same reason for every frame, and per egress port the same frames
// in the same order, bytes equal except the telemetry timestamps and clock nibble (the
// program states linux_mono; egress >= ingress is checked instead). Skipped, saying why,
// where the machine cannot load BPF programs.
#include <gtest/gtest.h>

#include <iostream>
#include <optional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "conformance_traffic.h"
#include "ebpf_switch.h"
#include "frame_compare.h"
#include "model_run.h"
#include "pcap_io.h"
#include "target_workspace.h"
#include "traffic.h"

namespace edgep4::testing {
namespace {

namespace fs = std::filesystem;

const std::set<std::string>& frame_statuses() {
  static const std::set<std::string> s = [] {
    std::set<std::string> names;
    for (int i = 0; i <= static_cast<int>(FrameStatus::ipv4_options); ++i)
      names.insert(std::string(frame_status_name(static_cast<FrameStatus>(i))));
    return names;
  }();
  return s;
}

struct EbpfRun {
  std::map<unsigned, std::vector<Frame>> out;
  std::vector<EbpfFrameResult> frames;
};

EbpfRun run_ebpf(EbpfTestSwitch& sw, const std::vector<TimedFrame>& inputs) {
  EbpfRun run;
  for (const auto& f : inputs) run.frames.push_back(sw.run(f.port, f.bytes, run.out));
  return run;
}

void expect_same_as_model(const ModelRun& model, const EbpfRun& run, unsigned fsr_cells, std::uint16_t udp_port) {
  ASSERT_EQ(model.frame_reasons.size(), run.frames.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < run.frames.size(); ++i) {
    std::string expected = model.frame_reasons[i];
    if (frame_statuses().count(expected) && expected != "ok") expected = "not_edgep4";
    if (run.frames[i].reason != expected && differing++ < 8)
      ADD_FAILURE() << "frame " << i + 1 << ": the model says " << model.frame_reasons[i] << ", the program "
                    << run.frames[i].reason;
  }
  EXPECT_EQ(differing, 0u) << "frames whose reason differs";
  DecodeOptions options;
  options.udp_ports = {udp_port};
  options.fsr_cells = fsr_cells;
  expect_ports_match(model.out, run.out, options, wire::TelemetryClockKind::linux_mono, "the eBPF program");
}

// A frame shorter than an Ethernet header cannot reach a tc program (BPF_PROG_TEST_RUN
// refuses it, and no interface delivers it): both sides get the captures without them.
void drop_runt_frames(const fs::path& file) {
  std::vector<std::pair<std::uint64_t, Frame>> kept;
  {
    PcapReader reader(file);
    CapturedFrame cf;
    while (reader.next(cf))
      if (cf.bytes.size() >= wire::kEthernetHeaderBytes) kept.emplace_back(cf.timestamp_ns, Frame(cf.bytes.begin(), cf.bytes.end()));
  }
  PcapWriter w(file);
  for (const auto& [ts, f] : kept) w.write(ts, f);
  w.commit();
}

std::set<unsigned> ports_of(const std::map<unsigned, fs::path>& inputs, const ModelRun& model) {
  std::set<unsigned> ports;
  for (const auto& [p, f] : inputs) ports.insert(p);
  for (const auto& [p, f] : model.out) ports.insert(p);
  return ports;
}

TEST(EbpfConformance, OperatorAndRobotTraffic) {
  EDGEP4_REQUIRE_EBPF();
  TargetWorkspace ws("tests/data/target/operator-robot.json");
  const unsigned cells = 15;
  Traffic op(cells, wire::kDefaultUdpPort, ws / "."), robot(cells, wire::kDefaultUdpPort, ws / ".");
  operator_robot_traffic(ws, op, robot);
  op.write(ws / "operator.pcap");
  robot.write(ws / "robot.pcap");
  drop_runt_frames(ws / "operator.pcap");
  drop_runt_frames(ws / "robot.pcap");
  const std::map<unsigned, fs::path> inputs = {{0, ws / "operator.pcap"}, {1, ws / "robot.pcap"}};
  const auto model = simulate(ws, inputs, "sim");
  ASSERT_FALSE(::testing::Test::HasFailure());

  EbpfTestSwitch sw(ws, ports_of(inputs, model));
  ASSERT_EQ(sw.problem(), "");
  const auto run = run_ebpf(sw, merged_inputs(inputs));
  expect_same_as_model(model, run, cells, wire::kDefaultUdpPort);
  expect_reasons(model, {"first_packet", "moved", "buttons_changed", "below_threshold", "unknown_tid", "forward_task",
                         "correct", "correct_saturated", "grip_ok", "grip_uncertain", "no_tool", "no_contact", "not_ipv4",
                         "not_udp", "wrong_port", "short_payload", "bad_payload_length", "ipv4_fragment",
                         "bad_udp_length", "bad_ipv4_header", "ipv4_options"});  // truncated_ethernet: runts only
  // The program's own counters agree with the model's totals.
  const auto& counts = ebpf::find_layout(sw.maps().layouts, ebpf::kReasonCountMap);
  const auto& names = EbpfTestSwitch::reason_names();
  for (std::size_t r = 0; r < names.size(); ++r) {
    if (names[r] == "not_edgep4" || names[r] == "truncated_capture") continue;
    const long long expected = model.reasons.count(names[r]) ? model.reasons.at(names[r]) : 0;
    EXPECT_EQ(static_cast<long long>(sw.program().maps().percpu_sums(counts, static_cast<std::uint32_t>(r)).at(0)), expected)
        << "reason_count[" << names[r] << "]";
  }
  std::cout << "[ ebpf conformance ] " << run.frames.size() << " frames in, " << model.frames_out << " out\n";
}

TEST(EbpfConformance, Grid4x4OnAnotherUdpPortAndPorts) {
  EDGEP4_REQUIRE_EBPF();
  TargetWorkspace ws("tests/data/target/grid-4x4.json");
  const unsigned cells = 16;
  const std::uint16_t udp = 20000;
  Traffic op(cells, udp, ws / "."), robot(cells, udp, ws / ".");
  grid_4x4_traffic(ws, op, robot);
  op.write(ws / "operator.pcap");
  robot.write(ws / "robot.pcap");
  drop_runt_frames(ws / "operator.pcap");
  drop_runt_frames(ws / "robot.pcap");
  const std::map<unsigned, fs::path> inputs = {{2, ws / "operator.pcap"}, {5, ws / "robot.pcap"}};
  const auto model = simulate(ws, inputs, "sim");
  ASSERT_FALSE(::testing::Test::HasFailure());
  EbpfTestSwitch sw(ws, ports_of(inputs, model));
  ASSERT_EQ(sw.problem(), "");
  const auto run = run_ebpf(sw, merged_inputs(inputs));
  expect_same_as_model(model, run, cells, udp);
  expect_reasons(model, {"first_packet", "moved", "buttons_changed", "below_threshold", "unknown_tid", "forward_task",
                         "correct", "correct_saturated", "grip_ok", "no_tool", "no_contact", "wrong_port"});
}

// Heartbeat on the program's clock (CLOCK_MONOTONIC): frames of a held position (TID 1,
// forwarded only first and on heartbeats) are run about 100 us apart. A forwarded frame's
// ingress time is its telemetry's; a dropped one is stamped with the clock read just before
// its run, which is no later than the program's reading: if the program found no heartbeat
// due, neither can the model at that time. The model on those stamps must send the same.
TEST(EbpfConformance, HeartbeatOnTheProgramClock) {
  EDGEP4_REQUIRE_EBPF();
  TargetWorkspace ws("tests/data/target/heartbeat.json");
  const std::size_t frames = 3000;
  Traffic t(15, wire::kDefaultUdpPort, ws / ".");
  for (std::size_t i = 0; i < frames; ++i) {
    CoordinateMetadata held = t.coords(1);
    held.x = 1000, held.y = -2000, held.z = static_cast<std::int16_t>(i % 7);  // moves of < 2 mm
    t.edgep4(held);
  }
  EbpfTestSwitch sw(ws, {0, 1});
  ASSERT_EQ(sw.problem(), "");
  EbpfRun run;
  std::vector<std::uint64_t> stamp(frames);
  std::size_t heartbeats = 0;
  DecodeOptions options;
  for (std::size_t i = 0; i < frames; ++i) {
    const std::size_t sent_before = run.out[1].size();
    run.frames.push_back(sw.run(0, t.frames()[i], run.out));
    stamp[i] = run.frames.back().before_ns;
    if (run.out[1].size() > sent_before) {
      DecodedFrame d;
      ASSERT_EQ(decode_edgep4_frame(run.out[1].back(), options, d), FrameStatus::ok);
      ASSERT_TRUE(d.has_telemetry);
      stamp[i] = d.telemetry.ingress_ts;
      if (d.telemetry.flags & wire::kFlagForcedHeartbeat) ++heartbeats;
    }
    const auto until = monotonic_ns() + 100000;
    while (monotonic_ns() < until) {
    }
  }
  EXPECT_GT(heartbeats, 10u) << "too few heartbeats to check the rule";
  {
    PcapWriter w(ws / "stamped.pcap");
    for (std::size_t i = 0; i < frames; ++i) w.write(stamp[i], t.frames()[i]);
    w.commit();
  }
  const auto model = simulate(ws, {{0, ws / "stamped.pcap"}}, "sim");
  expect_same_as_model(model, run, 15, wire::kDefaultUdpPort);
  expect_reasons(model, {"first_packet", "heartbeat", "below_threshold"});
}

// The verifier gate: every tasks file the P4 compile gate renders, and the largest array the
// wire format carries (16x16, 32 641 table entries), rendered for eBPF, compiled with -Werror
// and accepted by this kernel's verifier.
class EbpfVerifierGate : public ::testing::TestWithParam<std::string> {};

TEST_P(EbpfVerifierGate, RenderedProgramLoads) {
  EDGEP4_REQUIRE_EBPF();
  ScratchDir dir;
  fs::path tasks;
  std::optional<TargetWorkspace> ws;  // the gate's files name tables a workspace generates
  if (GetParam() == "examples/tasks-16x16.json") {
    // Its table (8 MB) is not shipped: made beside a copy, as the README does.
    const auto g = run_edgep4({"gen-table", "--geometry", source_path("examples/fsr-16x16.json").string(), "-o",
                               (dir.path() / "fsr-16x16.table.json").string()});
    ASSERT_EQ(g.exit_code, 0) << g.err;
    tasks = dir.path() / "tasks.json";
    fs::copy_file(source_path(GetParam()), tasks);
  } else {
    ws.emplace(GetParam());
    tasks = ws->tasks();
  }
  const auto out = dir.path() / "rendered";
  const auto r = run_edgep4({"render", "--tasks", tasks.string(), "--target", "ebpf", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  SystemProcessRunner runner;
  ebpf::compile_program(runner, out / std::string(ebpf::kProgramFile), dir.path() / "edgep4.bpf.o");
  ebpf::LoadedProgram program(dir.path() / "edgep4.bpf.o");
  // The 16x16 maps.json (32 641 pose entries, 7 MB) takes minutes to read and write in the
  // sanitizer build: for it the gate is the verifier; the others are filled and read back.
  if (GetParam() == "examples/tasks-16x16.json") return;
  const auto maps = ebpf::load_maps_file(out / std::string(ebpf::kMapsFile));
  program.check_layouts(maps.layouts);
  program.maps().write_entries(maps.layouts, maps.entries);
  EXPECT_EQ(program.maps().verify_entries(maps.layouts, maps.entries), std::vector<std::string>{});
}

std::vector<std::string> verifier_gate_files() {
  auto files = gate_task_files();
  files.push_back("examples/tasks-16x16.json");
  return files;
}

INSTANTIATE_TEST_SUITE_P(TasksFiles, EbpfVerifierGate, ::testing::ValuesIn(verifier_gate_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = std::filesystem::path(info.param).stem().string();
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace edgep4::testing
