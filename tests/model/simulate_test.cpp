// edgep4 synth -> edgep4 simulate through the binary: counts, outputs, determinism and
// bad input.
#include <gtest/gtest.h>
#include <pcap/pcap.h>

#include <cstdlib>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "error.h"
#include "frame.h"
#include "pcap_io.h"
#include "pose_table.h"
#include "simulate.h"
#include "task_config.h"
#include "test_support.h"

namespace edgep4 {
namespace {
using testing::run_edgep4;
using testing::ScratchDir;
using testing::slurp;
using testing::source_path;
using testing::write_text;

struct Captured {
  std::uint64_t ts;
  std::vector<std::uint8_t> bytes;
};

std::vector<Captured> read_all(const std::filesystem::path& p) {
  PcapReader r(p);
  std::vector<Captured> out;
  CapturedFrame f;
  while (r.next(f)) out.push_back({f.timestamp_ns, {f.bytes.begin(), f.bytes.end()}});
  return out;
}

std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

nlohmann::json summary(const std::filesystem::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

// The paper's tremor filter written out independently of lib/model_rules (no heartbeat,
// buttons never change in synth traces): how many of these frames leave the switch?
std::uint64_t independent_tremor_count(const std::vector<Captured>& frames, int threshold_units) {
  DecodeOptions opts;
  std::uint64_t sent = 0;
  bool have = false;
  long ox = 0, oy = 0, oz = 0;
  for (const auto& f : frames) {
    DecodedFrame d;
    EXPECT_EQ(decode_edgep4_frame(f.bytes, opts, d), FrameStatus::ok);
    const long x = d.coordinates.x, y = d.coordinates.y, z = d.coordinates.z;
    if (!have || std::labs(x - ox) + std::labs(y - oy) + std::labs(z - oz) > threshold_units) {
      ++sent;
      have = true;
      ox = x;
      oy = y;
      oz = z;
    }
  }
  return sent;
}

TEST(SimulateEndToEnd, SpiralThroughTheOperatorSwitch) {
  ScratchDir dir;
  const auto in = dir / "spiral.pcap";
  auto r = run_edgep4({"synth", "operator", "--task", "spiral", "--seed", "3", "-o", in.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = dir / "out";
  r = run_edgep4({"simulate", "--tasks", source_path("examples/tasks-operator.json").string(), "--in", in.string(),
                  "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const auto input = read_all(in);
  ASSERT_EQ(input.size(), 15000u);
  const std::uint64_t expected_sent = independent_tremor_count(input, 50);  // 0.5 mm at 100 units/mm
  const auto s = summary(out);
  EXPECT_EQ(s["frames"], 15000);
  EXPECT_EQ(s["verdicts"]["forward"], expected_sent);
  EXPECT_EQ(s["verdicts"]["drop"], 15000 - expected_sent);
  EXPECT_EQ(s["verdicts"]["clone"], 0);
  // The paper's regime: 94.6 % reduction for its spiral at 0.5 mm.
  const double reduction = s["bindings"][0]["traffic_reduction_percent"];
  EXPECT_GT(reduction, 88.0);
  EXPECT_LT(reduction, 97.0);
  EXPECT_NE(r.out.find(fmt::format("frames 15000: forward {}, drop {}, clone 0", expected_sent,
                                   15000 - expected_sent)),
            std::string::npos)
      << r.out;

  // Forwarded frames went to the robot side with telemetry; nothing came back.
  const auto robot = read_all(out / "port-1.pcap");
  ASSERT_EQ(robot.size(), expected_sent);
  EXPECT_TRUE(read_all(out / "port-0.pcap").empty());
  DecodedFrame first;
  ASSERT_EQ(decode_edgep4_frame(robot[0].bytes, DecodeOptions{}, first), FrameStatus::ok);
  ASSERT_TRUE(first.has_telemetry);
  EXPECT_EQ(first.telemetry.ingress_ts, input[0].ts);
  EXPECT_EQ(first.telemetry.egress_ts, input[0].ts + 120);
  EXPECT_EQ(robot[0].ts, input[0].ts + 120);
  EXPECT_EQ(first.telemetry.packet_length, input[0].bytes.size());
  EXPECT_EQ(first.telemetry.ingress_port, 0);
  EXPECT_EQ(first.telemetry.egress_port, 1);
  EXPECT_EQ(wire::telemetry_task_of(first.telemetry.flags), wire::TaskKind::tremor_suppression);

  // One decision line per frame, in frame order, agreeing with the summary.
  const auto csv = read_csv(out / "decisions.csv");
  ASSERT_EQ(csv.size(), 15001u);
  EXPECT_EQ(csv[0], (std::vector<std::string>{"frame", "sid", "tid", "task", "verdict", "reason", "binding",
                                              "ingress_port", "egress_ports", "timestamp_ns"}));
  EXPECT_EQ(csv[1], (std::vector<std::string>{"1", "0", "1", "tremor_suppression", "forward", "first_packet",
                                              "tremor", "0", "1", std::to_string(input[0].ts)}));
  std::uint64_t forwards = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    ASSERT_EQ(csv[i].size(), 10u) << i;
    EXPECT_EQ(csv[i][0], std::to_string(i));
    if (csv[i][4] == "forward") {
      ++forwards;
      EXPECT_TRUE(csv[i][5] == "moved" || csv[i][5] == "first_packet") << csv[i][5];
    } else {
      EXPECT_EQ(csv[i][4], "drop");
      EXPECT_EQ(csv[i][5], "below_threshold");
      EXPECT_EQ(csv[i][8], "");
    }
  }
  EXPECT_EQ(forwards, expected_sent);
}

TEST(SimulateEndToEnd, TiltedGripIsCorrectedByTheRobotSwitch) {
  ScratchDir dir;
  const auto in = dir / "grip.pcap";
  auto r = run_edgep4({"synth", "grip", "--case", "tilted", "--angle", "30", "-o", in.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = dir / "out";
  r = run_edgep4({"simulate", "--tasks", source_path("examples/tasks-robot.json").string(), "--in", in.string(),
                  "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 1 s at 125 Hz; the gripper is open for the first 0.2 s (25 frames), then the tool lies
  // from cell 0 to cell 14 (see GripTrace.CoverageFollowsTheToolAxis).
  const auto s = summary(out);
  EXPECT_EQ(s["frames"], 125);
  EXPECT_EQ(s["verdicts"]["clone"], 100);
  EXPECT_EQ(s["verdicts"]["forward"], 25);
  EXPECT_EQ(s["reasons"]["no_contact"], 25);
  EXPECT_EQ(s["reasons"]["correct"], 100);

  const PoseTable table = load_pose_table(source_path("examples/fsr-5x3.table.json"));
  const PoseEntry* entry = table.lookup(0, 14, false);
  ASSERT_NE(entry, nullptr);
  ASSERT_EQ(entry->action, PoseAction::correct);
  const auto operator_side = read_all(out / "port-0.pcap");
  const auto robot_side = read_all(out / "port-1.pcap");
  ASSERT_EQ(operator_side.size(), 125u);
  ASSERT_EQ(robot_side.size(), 100u);
  for (const auto& f : robot_side) {
    DecodedFrame d;
    ASSERT_EQ(decode_edgep4_frame(f.bytes, DecodeOptions{}, d), FrameStatus::ok);
    EXPECT_EQ(d.coordinates.x, 15000 + entry->fixed.dx);
    EXPECT_EQ(d.coordinates.y, -12000 + entry->fixed.dy);
    EXPECT_EQ(d.coordinates.qz, entry->fixed.qz);
    EXPECT_EQ(d.coordinates.qw, entry->fixed.qw);
    EXPECT_EQ(wire::grip_status_of(d.coordinates.tid), wire::GripStatus::corrected);
    EXPECT_EQ(d.telemetry.flags & wire::kFlagClone, wire::kFlagClone);
    EXPECT_EQ(d.telemetry.egress_ts - d.telemetry.ingress_ts, 120u + 340u);
  }
  DecodedFrame last;
  ASSERT_EQ(decode_edgep4_frame(operator_side.back().bytes, DecodeOptions{}, last), FrameStatus::ok);
  EXPECT_EQ(wire::grip_status_of(last.coordinates.tid), wire::GripStatus::corrected);
  EXPECT_EQ(last.coordinates.x, 15000);  // the operator sees the robot's real pose
}

TEST(SimulateEndToEnd, GripCasesReportGripOkAndNoTool) {
  ScratchDir dir;
  for (const std::string c : {"correct", "empty"}) {
    const auto in = dir / (c + ".pcap");
    ASSERT_EQ(run_edgep4({"synth", "grip", "--case", c, "--seconds", "0.4", "-o", in.string()}).exit_code, 0);
    const auto out = dir / ("out-" + c);
    const auto r = run_edgep4({"simulate", "--tasks", source_path("examples/tasks-robot.json").string(), "--in",
                               in.string(), "--out", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto s = summary(out);
    EXPECT_EQ(s["frames"], 50);
    EXPECT_EQ(s["verdicts"]["forward"], 50);
    EXPECT_EQ(s["reasons"][c == "correct" ? "grip_ok" : "no_tool"], 25);
    EXPECT_EQ(s["reasons"]["no_contact"], 25);
  }
}

TEST(SimulateEndToEnd, TwoInputsAreMergedByTimestampOnTheirPorts) {
  ScratchDir dir;
  const auto ops = dir / "ops.pcap";
  const auto fb = dir / "fb.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "hold", "--seconds", "1", "-o", ops.string()}).exit_code, 0);
  ASSERT_EQ(run_edgep4({"synth", "grip", "--seconds", "1", "-o", fb.string()}).exit_code, 0);
  const auto out = dir / "out";
  const auto r = run_edgep4({"simulate", "--tasks", source_path("examples/tasks-robot.json").string(), "--in",
                             ops.string() + ":0", "--in", fb.string() + ":1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(out);
  EXPECT_EQ(s["frames"], 1125);
  EXPECT_EQ(s["inputs"][0]["frames"], 1000);
  EXPECT_EQ(s["inputs"][1]["port"], 1);
  EXPECT_EQ(s["bindings"][1]["name"], "commands");
  EXPECT_EQ(s["bindings"][1]["frames"], 1000);  // TID 1 on port 0: forwarded to the robot
  EXPECT_EQ(s["bindings"][0]["frames"], 125);
  const auto csv = read_csv(out / "decisions.csv");
  std::uint64_t last = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const std::uint64_t ts = std::stoull(csv[i][9]);
    EXPECT_GE(ts, last) << i;
    last = ts;
  }
  // Robot side gets the 1000 commands and the 100 clones.
  EXPECT_EQ(read_all(out / "port-1.pcap").size(), 1100u);
  EXPECT_EQ(read_all(out / "port-0.pcap").size(), 125u);
}

TEST(SimulateEndToEnd, SynthAndSimulateAreDeterministic) {
  ScratchDir dir;
  for (const char* name : {"a", "b"}) {
    ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "line", "--seed", "11", "-o",
                          (dir / (std::string(name) + ".pcap")).string(), "--csv",
                          (dir / (std::string(name) + ".csv")).string()})
                  .exit_code,
              0);
  }
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "line", "--seed", "12", "-o", (dir / "c.pcap").string()})
                .exit_code,
            0);
  EXPECT_EQ(slurp(dir / "a.pcap"), slurp(dir / "b.pcap"));
  EXPECT_EQ(slurp(dir / "a.csv"), slurp(dir / "b.csv"));
  EXPECT_NE(slurp(dir / "a.pcap"), slurp(dir / "c.pcap"));
  const auto csv = read_csv(dir / "a.csv");
  ASSERT_EQ(csv.size(), 5001u);
  EXPECT_EQ(csv[0].size(), 12u + 15u + 3u);

  for (const char* name : {"out1", "out2"}) {
    ASSERT_EQ(run_edgep4({"simulate", "--tasks", source_path("examples/tasks-operator.json").string(), "--in",
                          (dir / "a.pcap").string(), "--out", (dir / name).string()})
                  .exit_code,
              0);
  }
  for (const char* file : {"port-0.pcap", "port-1.pcap", "decisions.csv", "summary.json"})
    EXPECT_EQ(slurp(dir / "out1" / file), slurp(dir / "out2" / file)) << file;
}

TEST(SimulateEndToEnd, ButtonPressesAreForwardedThroughTheFilter) {
  ScratchDir dir;
  const auto in = dir / "hold.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "hold", "--seconds", "2", "--press", "0.5:1.25", "-o",
                        in.string()})
                .exit_code,
            0);
  const auto out = dir / "out";
  ASSERT_EQ(run_edgep4({"simulate", "--tasks", source_path("examples/tasks-operator.json").string(), "--in",
                        in.string(), "--out", out.string()})
                .exit_code,
            0);
  const auto s = summary(out);
  EXPECT_EQ(s["reasons"]["buttons_changed"], 2);  // press and release
  const auto csv = read_csv(out / "decisions.csv");
  EXPECT_EQ(csv[501][5], "buttons_changed");   // frame 501 is t = 0.5 s
  EXPECT_EQ(csv[1251][5], "buttons_changed");  // t = 1.25 s
}

TEST(SimulateEndToEnd, HeartbeatKeepsTheRobotFedWhileHolding) {
  ScratchDir dir;
  const auto in = dir / "hold.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "hold", "--seconds", "2", "--jitter-us", "0", "-o",
                        in.string()})
                .exit_code,
            0);
  write_text(dir / "tasks.json", R"({"ports": {"operator": 0, "robot": 1}, "default_ingress_port": 0,
      "bindings": [{"name": "tremor", "tid": 1, "task": "tremor_suppression", "threshold_mm": 0.5,
                    "heartbeat_ms": 100}]})");
  const auto out = dir / "out";
  ASSERT_EQ(run_edgep4({"simulate", "--tasks", (dir / "tasks.json").string(), "--in", in.string(), "--out",
                        out.string()})
                .exit_code,
            0);
  const auto csv = read_csv(out / "decisions.csv");
  // Without jitter frame k arrives at k ms: every forward restarts the 100 ms clock, so the
  // gaps between forwarded frames are never longer than 100 frames.
  std::uint64_t last = 0, heartbeats = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    if (csv[i][4] != "forward") continue;
    EXPECT_LE(i - last, 100u) << i;
    last = i;
    heartbeats += csv[i][5] == "heartbeat";
  }
  EXPECT_GE(heartbeats, 15u);  // 2 s of holding still: mostly heartbeats
  const auto robot = read_all(out / "port-1.pcap");
  bool flagged = false;
  for (const auto& f : robot) {
    DecodedFrame d;
    ASSERT_EQ(decode_edgep4_frame(f.bytes, DecodeOptions{}, d), FrameStatus::ok);
    flagged |= (d.telemetry.flags & wire::kFlagForcedHeartbeat) != 0;
  }
  EXPECT_TRUE(flagged);
}

TEST(SimulateInputs, PortSuffixIsOnlyDigitsAfterTheLastColon) {
  TaskConfig c;
  c.default_ingress_port = 4;
  EXPECT_EQ(parse_input_spec("a.pcap:1", c).port, 1);
  EXPECT_EQ(parse_input_spec("a.pcap:1", c).file, "a.pcap");
  EXPECT_EQ(parse_input_spec("dir:x/a.pcap", c).file, "dir:x/a.pcap");
  EXPECT_EQ(parse_input_spec("dir:x/a.pcap", c).port, 4);
  EXPECT_EQ(parse_input_spec("a:1:2", c).file, "a:1");
  EXPECT_EQ(parse_input_spec("a:1:2", c).port, 2);
  EXPECT_EQ(parse_input_spec("a.pcap:", c).file, "a.pcap:");
  EXPECT_EQ(parse_input_spec("a.pcap:65535", c).port, 65535);
  EXPECT_THROW(parse_input_spec("a.pcap:65536", c), InputError);
  c.default_ingress_port.reset();
  EXPECT_THROW(parse_input_spec("a.pcap", c), InputError);
}

// ------------------------------------------------------------------------------- bad input
class SimulateBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "hold", "--seconds", "0.1", "-o", good.string()}).exit_code,
              0);
  }
  testing::CommandResult simulate(const std::filesystem::path& in, const std::string& tasks = "") {
    return run_edgep4({"simulate", "--tasks", tasks.empty() ? source_path("examples/tasks-operator.json").string() : tasks,
                       "--in", in.string(), "--out", out.string()});
  }
  ScratchDir dir;
  std::filesystem::path good = dir / "good.pcap";
  std::filesystem::path out = dir / "out";
};

TEST_F(SimulateBadInput, MissingNotACaptureAndTruncated) {
  auto r = simulate(dir / "nope.pcap");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.pcap: no such file"), std::string::npos) << r.err;

  write_text(dir / "text.pcap", "this is not a capture\n");
  r = simulate(dir / "text.pcap");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("text.pcap: not a readable pcap/pcapng capture"), std::string::npos) << r.err;

  const std::string bytes = slurp(good);
  write_text(dir / "cut.pcap", bytes.substr(0, bytes.size() - 30));
  r = simulate(dir / "cut.pcap");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.pcap: damaged capture after frame 99"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// The file limit is hit after decisions.csv went to the writer thread (past its first
// 4 MiB): the error is still the command's, and nothing is left behind.
TEST(SimulateFullDisk, AWriteFailingBehindTheRunFailsItAndLeavesNothing) {
  ScratchDir dir;
  const std::string cd = "cd " + testing::shell_quote(dir.path().string()) + " && ";
  const std::string bin = testing::shell_quote(EDGEP4_BINARY);
  ASSERT_EQ(testing::run_shell(cd + bin + " synth operator --task line --seconds 100 -o in.pcap").exit_code, 0);
  const auto r = testing::run_shell(cd + "ulimit -f 6144; trap '' XFSZ; " + bin + " simulate --tasks " +
                                    testing::shell_quote(testing::source_path("examples/tasks-operator.json").string()) +
                                    " --in in.pcap -o s");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("decisions.csv: write failed: File too large"), std::string::npos) << r.err;
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"in.pcap"});
}

TEST_F(SimulateBadInput, FailedRunLeavesAnExistingOutputDirectoryAlone) {
  std::filesystem::create_directories(out);
  write_text(out / "marker", "previous run");
  const std::string bytes = slurp(good);
  write_text(dir / "cut.pcap", bytes.substr(0, bytes.size() - 30));
  EXPECT_EQ(simulate(dir / "cut.pcap").exit_code, 2);
  EXPECT_EQ(slurp(out / "marker"), "previous run");
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".out.tmp"), std::string::npos) << e.path();
}

TEST_F(SimulateBadInput, UnsupportedLinkType) {
  pcap_t* dead = pcap_open_dead(DLT_RAW, 65535);
  const auto raw = dir / "raw.pcap";
  pcap_dumper_t* d = pcap_dump_open(dead, raw.c_str());
  ASSERT_NE(d, nullptr);
  pcap_dump_close(d);
  pcap_close(dead);
  const auto r = simulate(raw);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unsupported link type"), std::string::npos) << r.err;
}

TEST_F(SimulateBadInput, BadTasksFiles) {
  write_text(dir / "unknown.json", R"({"ports": {"operator": 0, "robot": 1}, "default_ingress_port": 0,
      "bindings": [{"name": "x", "tid": 1, "task": "levitate"}]})");
  auto r = simulate(good, (dir / "unknown.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown.json: field 'bindings[0].task' = \"levitate\": unknown task"), std::string::npos)
      << r.err;

  write_text(dir / "notable.json", R"({"ports": {"operator": 0, "robot": 1}, "default_ingress_port": 1,
      "bindings": [{"name": "g", "tid": 2, "task": "pose_correction", "table": "missing.table.json"}]})");
  r = simulate(good, (dir / "notable.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("notable.json: field 'bindings[0].table' = \"missing.table.json\": no such table file"),
            std::string::npos)
      << r.err;

  r = run_edgep4({"simulate", "--tasks", (dir / "absent.json").string(), "--in", good.string(), "--out",
                  out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("absent.json: no such file"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(SimulateBadInput, IngressPortSpecs) {
  write_text(dir / "noport.json", R"({"ports": {"operator": 0, "robot": 1}, "bindings": []})");
  auto r = simulate(good, (dir / "noport.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no ingress port; write --in " + good.string() + ":PORT or set default_ingress_port"),
            std::string::npos)
      << r.err;
  r = run_edgep4({"simulate", "--tasks", (dir / "noport.json").string(), "--in", good.string() + ":70000", "--out",
                  out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("port 70000 is not in 0..65535"), std::string::npos) << r.err;
  r = run_edgep4({"simulate", "--tasks", (dir / "noport.json").string(), "--in", good.string() + ":0", "--out",
                  out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(summary(out)["reasons"]["unknown_tid"], 100);
}

TEST_F(SimulateBadInput, SingleBadFramesAreCountedNotFatal) {
  // A runt, a UDP frame on our port with a short payload, a frame cut by the snaplen, and
  // one good frame.
  const auto mixed = dir / "mixed.pcap";
  pcap_t* dead = pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 65535, PCAP_TSTAMP_PRECISION_NANO);
  pcap_dumper_t* d = pcap_dump_open(dead, mixed.c_str());
  ASSERT_NE(d, nullptr);
  auto dump = [&](const std::vector<std::uint8_t>& f, std::uint32_t len, long ns) {
    pcap_pkthdr h{};
    h.ts.tv_sec = 100;
    h.ts.tv_usec = ns;
    h.caplen = static_cast<bpf_u_int32>(f.size());
    h.len = len;
    pcap_dump(reinterpret_cast<u_char*>(d), &h, f.data());
  };
  const std::vector<std::uint8_t> runt(10, 0xFF);
  const std::vector<std::uint8_t> short_payload = build_udp_frame(FrameAddressing{}, std::vector<std::uint8_t>(8, 1));
  CoordinateMetadata m;
  m.tid = 1;
  m.fsr_count = 15;
  const std::vector<std::uint8_t> good_frame = build_edgep4_frame(FrameAddressing{}, m);
  const std::vector<std::uint8_t> cut(good_frame.begin(), good_frame.begin() + 40);
  dump(runt, 10, 1);
  dump(short_payload, static_cast<std::uint32_t>(short_payload.size()), 2);
  dump(cut, static_cast<std::uint32_t>(good_frame.size()), 3);
  dump(good_frame, static_cast<std::uint32_t>(good_frame.size()), 4);
  pcap_dump_close(d);
  pcap_close(dead);

  const auto r = simulate(mixed);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = summary(out);
  EXPECT_EQ(s["frames"], 4);
  EXPECT_EQ(s["reasons"]["truncated_ethernet"], 1);
  EXPECT_EQ(s["reasons"]["short_payload"], 1);
  EXPECT_EQ(s["reasons"]["truncated_capture"], 1);
  EXPECT_EQ(s["reasons"]["first_packet"], 1);
  EXPECT_EQ(s["not_edgep4"], 2);
  const auto csv = read_csv(out / "decisions.csv");
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[1][4], "forward");
  EXPECT_EQ(csv[1][5], "truncated_ethernet");
  EXPECT_EQ(csv[3][4], "drop");
  EXPECT_EQ(csv[3][5], "truncated_capture");
  // The two unparsed frames reach the robot side byte for byte, before the good one.
  const auto robot = read_all(out / "port-1.pcap");
  ASSERT_EQ(robot.size(), 3u);
  EXPECT_EQ(robot[0].bytes, runt);
  EXPECT_EQ(robot[1].bytes, short_payload);
}

TEST(SynthBadInput, OptionsAreChecked) {
  ScratchDir dir;
  const auto o = (dir / "x.pcap").string();
  auto r = run_edgep4({"synth", "grip", "--case", "correct", "--angle", "10", "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("options --angle/--offset apply to --case tilted only"), std::string::npos) << r.err;
  r = run_edgep4({"synth", "operator", "--task", "circle", "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  r = run_edgep4({"synth", "operator", "--task", "hold", "--vlan", "5000", "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("option --vlan = 5000: VLAN id must be 0..4094"), std::string::npos) << r.err;
  r = run_edgep4({"synth", "operator", "--task", "hold", "--press", "3", "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("option --press = 3: expected START:END"), std::string::npos) << r.err;
  r = run_edgep4({"synth", "operator", "--task", "spiral", "--position-units-per-mm", "1000", "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("does not fit int16"), std::string::npos) << r.err;
  r = run_edgep4({"synth", "grip", "--geometry", (dir / "none.json").string(), "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(o));
}

TEST(SimulateBench, ReportsFramesPerSecond) {
  ScratchDir dir;
  const auto in = dir / "line.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "line", "--seconds", "1", "-o", in.string()}).exit_code, 0);
  const auto r = run_edgep4({"simulate", "--tasks", source_path("examples/tasks-operator.json").string(), "--in",
                             in.string(), "--bench", "--bench-seconds", "0.05"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames/s"), std::string::npos) << r.out;
}

TEST(Examples, CommittedTableMatchesGenTable) {
  ScratchDir dir;
  const auto fresh = dir / "table.json";
  ASSERT_EQ(run_edgep4({"gen-table", "--geometry", source_path("examples/fsr-5x3.json").string(), "-o",
                        fresh.string()})
                .exit_code,
            0);
  EXPECT_EQ(slurp(fresh), slurp(source_path("examples/fsr-5x3.table.json")))
      << "regenerate: build/edgep4 gen-table --geometry examples/fsr-5x3.json -o examples/fsr-5x3.table.json";
}

TEST(Examples, TaskFilesLoad) {
  const TaskConfig op = load_tasks(source_path("examples/tasks-operator.json"));
  ASSERT_NE(op.find_binding("tremor"), nullptr);
  EXPECT_EQ(op.find_binding("tremor")->tremor.threshold_units, 50u);
  const TaskConfig robot = load_tasks(source_path("examples/tasks-robot.json"));
  ASSERT_NE(robot.find_binding("grip"), nullptr);
  EXPECT_EQ(robot.find_binding("grip")->pose.table.entries.size(), pose_table_entry_count(15));
}

}  // namespace
}  // namespace edgep4
