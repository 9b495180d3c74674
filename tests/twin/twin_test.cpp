// The closed-loop twin: link model values worked out by hand, loop times through every hop
// of a jitter-free topology, the network load against the switch model alone, analyze on the
// twin's captures, determinism and input errors.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "error.h"
#include "link_model.h"
#include "output_directory.h"
#include "pcap_io.h"
#include "frame.h"
#include <array>
#include <map>
#include <set>
#include "switch_model.h"
#include "synth.h"
#include "test_support.h"
#include "topology.h"
#include "twin_report.h"
#include "twin_run.h"

namespace edgep4 {
namespace {

using testing::run_edgep4;
using testing::ScratchDir;
using testing::slurp;
using testing::source_path;

// A topology over the example tasks files, without any randomness in the timing: links of
// fixed delay, no jitter, no bandwidth limit, no loss, a robot sending exactly on its period.
std::string exact_topology(const std::string& extra_robot = "", const std::string& network = R"({"delay_us": 50})") {
  return fmt::format(R"({{
  "seconds": 2, "seed": 7,
  "switches": {{"edge1": {{"tasks": "tasks-operator.json"}}, "edge2": {{"tasks": "tasks-robot.json"}}}},
  "links": {{"operator": {{"delay_us": 25}}, "network": {}, "robot": {{"delay_us": 25}}}},
  "operator": {{"trace": {{"task": "spiral", "jitter_us": 0}}, "baseline": {{"reaction_ms": 0}}}},
  "robot": {{"feedback_hz": 1000, "jitter_us": 0, "events": [{{"at_s": 1.0003, "tilt_deg": 30}}]{}}}
}})",
                     network, extra_robot);
}

Topology parse(const std::string& text) {
  return parse_topology(text, "topology.json", source_path("examples"));
}

TEST(LinkModel, DelayPlusSerialisationAndAQueueBehindTheFrameBefore) {
  LinkSpec spec;
  spec.delay_us = 10;
  spec.bandwidth_mbps = 100;
  LinkDirection link(spec, 1);
  // 126 bytes + 24 of preamble, FCS and gap = 1 200 bits at 100 Mbit/s = 12 us, then 10 us.
  EXPECT_EQ(link.transmit(1'000'000, 126), 1'022'000u);
  // Sent at the same instant: waits for the first to leave the wire (12 us) before its own 12 us.
  EXPECT_EQ(link.transmit(1'000'000, 126), 1'034'000u);
  // Sent after the wire is free again: no queue.
  EXPECT_EQ(link.transmit(2'000'000, 126), 2'022'000u);
}

TEST(LinkModel, JitterNeverReordersAndLossIsDrawnPerFrame) {
  LinkSpec spec;
  spec.delay_us = 100;
  spec.jitter = JitterKind::normal;
  spec.jitter_us = 80;
  spec.loss = 0.25;
  LinkDirection link(spec, 3);
  std::uint64_t previous = 0, lost = 0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    const auto at = link.transmit(i * 10'000, 130);  // every 10 us: far closer than the jitter
    if (!at) {
      ++lost;
      continue;
    }
    EXPECT_GE(*at, previous);
    EXPECT_GE(*at, i * 10'000);
    previous = *at;
  }
  EXPECT_NEAR(static_cast<double>(lost), 5000, 250);  // 25 %, within 4 sigma (61)
}

TEST(LinkModel, SeedsDifferPerLinkAndDirection) {
  EXPECT_NE(link_seed(1, "network", 0), link_seed(1, "network", 1));
  EXPECT_NE(link_seed(1, "network", 0), link_seed(1, "robot", 0));
  EXPECT_NE(link_seed(1, "network", 0), link_seed(2, "network", 0));
  EXPECT_EQ(link_seed(1, "network", 0), link_seed(1, "network", 0));
}

// Every hop of the jitter-free topology, by hand. The tilt at 1.0003 s is seen by the
// feedback of 1.001 s (0.7 ms later). Switch residences: a pose frame 120 ns (telemetry),
// its clone 120 + 340 ns; a forwarded frame 120 ns.
//  edge:     feedback -> robot link 25 us -> clone 460 ns -> robot link 25 us = 50.46 us
//  told:     feedback -> 25 us -> 120 ns -> network 50 us -> 120 ns -> operator link 25 us = 100.24 us
//  baseline: told, then the operator's correction back the same way = 200.48 us
TEST(Twin, LoopTimesThroughEveryHopOfAJitterFreeTopology) {
  const Topology t = parse(exact_topology());
  const TwinResult r = run_twin(t, nullptr);
  const TwinRun& edge = *r.find(TwinVariant::edge);
  ASSERT_EQ(edge.events.size(), 1u);
  EXPECT_EQ(edge.events[0].corrected_ns, 700'000u + 50'460u);
  EXPECT_EQ(edge.events[0].straight_ns, 700'000u + 50'460u);  // regrip_ms 0
  EXPECT_EQ(edge.events[0].operator_told_ns, 700'000u + 100'240u);
  EXPECT_EQ(edge.loop_matched, 1u);  // one crooked feedback: the robot sits straight before the next
  EXPECT_EQ(edge.loop_ns.min(), 50'460u);
  EXPECT_EQ(edge.loop_ns.max(), 50'460u);
  EXPECT_EQ(edge.corrections_applied, 1u);

  const TwinRun& base = *r.find(TwinVariant::operator_baseline);
  EXPECT_EQ(base.events[0].corrected_ns, 700'000u + 200'480u);
  EXPECT_EQ(base.events[0].operator_told_ns, 700'000u + 100'240u);
  EXPECT_EQ(base.operator_loop_ns.min(), 200'480u);
  // The tool is straight again before the feedback of 1.002 s: one correction is enough.
  EXPECT_EQ(base.operator_corrections_sent, 1u);
  EXPECT_EQ(base.loop_matched, 0u);  // no clone in the baseline
}

TEST(Twin, RegripTimeDelaysTheStraightToolNotTheCorrection) {
  const Topology t = parse(exact_topology(R"(, "regrip_ms": 40)"));
  const TwinResult result = run_twin(t, nullptr);  // held: find() points into it
  const TwinRun& edge = *result.find(TwinVariant::edge);
  EXPECT_EQ(edge.events[0].corrected_ns, 750'460u);
  EXPECT_EQ(edge.events[0].straight_ns, 750'460u + 40'000'000u);
  // Crooked feedback keeps coming during the regrip: each gets a clone, only the first is applied.
  EXPECT_GE(edge.loop_matched, 39u);
  EXPECT_EQ(edge.corrections_applied, 1u);
}

// The robot's feedback positions by SID, from the robot host's capture of a run.
std::map<std::uint16_t, std::array<std::int16_t, 3>> feedback_positions(const Topology& t, const std::filesystem::path& dir) {
  {
    OutputDirectory out(dir, "twin", "--out");
    run_twin(t, &out);
    out.commit();
  }
  PcapReader reader(dir / "edge-host-robot.pcap");
  CapturedFrame f;
  DecodedFrame d;
  const DecodeOptions options{{t.edge2.udp_port}, t.edge2.fsr_cells};
  std::map<std::uint16_t, std::array<std::int16_t, 3>> out;
  while (reader.next(f))
    if (decode_edgep4_frame(f.bytes, options, d) == FrameStatus::ok && !d.has_telemetry &&
        wire::task_id_of(d.coordinates.tid) == t.robot_host.tid)
      out[d.coordinates.sid] = {d.coordinates.x, d.coordinates.y, d.coordinates.z};
  return out;
}

// The clones for feedback sent during a regrip carry the already-corrected pose plus the
// correction again: applied, they would walk the tool off (each adds dx once more). Only the
// first moves it, so with links of fixed delay the robot reports the same positions as when the
// regrip is instant and no further clone comes.
TEST(Twin, CorrectionsDuringARegripDoNotMoveTheTool) {
  ScratchDir dir;
  const auto slow = feedback_positions(parse(exact_topology(R"(, "regrip_ms": 200)")), dir / "slow");
  const auto instant = feedback_positions(parse(exact_topology()), dir / "instant");
  ASSERT_EQ(slow.size(), instant.size());
  EXPECT_TRUE(slow == instant);
}

// A second slip before the first is corrected: each correction and report is credited to the
// event whose feedback it answers, and a correction computed for the earlier grip does not move
// the tool out of the later one.
TEST(Twin, CorrectionsBelongToTheEventOfTheFeedbackTheyAnswer) {
  std::string text = exact_topology("", R"({"delay_us": 20000})");
  text.replace(text.find(R"([{"at_s": 1.0003, "tilt_deg": 30}])"), std::string(R"([{"at_s": 1.0003, "tilt_deg": 30}])").size(),
               R"([{"at_s": 1.0003, "tilt_deg": 30}, {"at_s": 1.0203, "tilt_deg": -20, "offset_mm": 2}])");
  const TwinResult r = run_twin(parse(text), nullptr);
  const TwinRun& base = *r.find(TwinVariant::operator_baseline);
  ASSERT_EQ(base.events.size(), 2u);
  // One way robot -> operator: 25 us + 120 ns + 20 ms + 120 ns + 25 us = 20.05024 ms. The 30 deg
  // report reaches the operator 0.7 ms + one way after its slip; its correction comes back after
  // the second slip, so it fixes nothing and counts for neither event.
  EXPECT_EQ(base.events[0].operator_told_ns, 700'000u + 20'050'240u);
  EXPECT_FALSE(base.events[0].corrected_ns);
  // The second slip is reported by its own feedback (a new crooked grip: the operator corrects
  // it at once) and corrected a round trip after its first feedback.
  EXPECT_EQ(base.events[1].operator_told_ns, 700'000u + 20'050'240u);
  EXPECT_EQ(base.events[1].corrected_ns, 700'000u + 2 * 20'050'240u);
}

TEST(Twin, ASwitchThatDropsTheOperatorsCorrectionsIsCounted) {
  ScratchDir dir;
  auto tasks = nlohmann::json::parse(slurp(source_path("examples/tasks-robot.json")));
  tasks["unknown_tid"] = "drop";  // the operator's corrections arrive with the robot's tid on the operator port
  tasks["bindings"][0]["table"] = source_path("examples/fsr-5x3.table.json").string();
  testing::write_text(dir / "robot.json", tasks.dump());
  std::string text = exact_topology();
  std::string quoted = "\"";  // built in steps: GCC 12 warns falsely (-Wrestrict) on "\"" + ...
  quoted += (dir / "robot.json").string();
  quoted += '"';
  text.replace(text.find("\"tasks-robot.json\""), 18, quoted);
  const TwinResult r = run_twin(parse(text), nullptr);
  const TwinRun& base = *r.find(TwinVariant::operator_baseline);
  EXPECT_FALSE(base.events[0].corrected_ns);
  EXPECT_EQ(base.switch_drops[1].at("unknown_tid"), base.operator_corrections_sent);
  EXPECT_GE(base.operator_corrections_sent, 1u);
}

// The commands that cross the network are exactly those Edge Switch 1's model forwards when the
// same trace is run through it alone (no link loses anything; heartbeat is off, so the shifted
// arrival times cannot change a decision).
TEST(Twin, NetworkCommandsAreWhatTheOperatorSwitchModelForwards) {
  const Topology t = parse(exact_topology());
  OperatorTraceOptions o = *t.operator_host.trace;
  OperatorTrace trace(o);
  SwitchModel model(t.edge1);
  SynthFrame f;
  std::uint64_t sent = 0, forwarded = 0;
  while (trace.next(f)) {
    const auto bytes = build_edgep4_frame(operator_to_robot_addressing({}), f.m);
    const Decision& d = model.process({bytes, static_cast<std::uint32_t>(bytes.size()), f.timestamp_ns, 0});
    ++sent;
    forwarded += d.egress_count;
  }
  const TwinResult r = run_twin(t, nullptr);
  const SuppressionFigures s = suppression_figures(r);
  EXPECT_EQ(s.with_frames, forwarded);
  EXPECT_EQ(s.without_frames, sent);
  EXPECT_LT(s.with_frames, s.without_frames);
  EXPECT_EQ(r.find(TwinVariant::edge)->commands_sent, sent);
}

// A capture of commands plays like the trace it was made from: re-timed to start at 0, the
// same frames at the same offsets, so every figure is the same.
TEST(Twin, ACommandCapturePlaysLikeTheTraceItWasMadeFrom) {
  ScratchDir dir;
  const Topology from_trace = parse(exact_topology());
  OperatorTraceOptions o = *from_trace.operator_host.trace;
  o.start_ns = kSynthEpochNs;
  OperatorTrace trace(o);
  SynthSourceOf<OperatorTrace> source(trace);
  write_synth_outputs(source, operator_to_robot_addressing({}), 100, dir / "commands.pcap", std::nullopt);
  std::string text = exact_topology();
  text.replace(text.find(R"("trace": {"task": "spiral", "jitter_us": 0})"),
               std::string(R"("trace": {"task": "spiral", "jitter_us": 0})").size(),
               "\"capture\": \"" + (dir / "commands.pcap").string() + "\"");
  const Topology from_capture = parse(text);
  ASSERT_FALSE(from_capture.operator_host.trace);
  const nlohmann::json a = twin_to_json(from_trace, run_twin(from_trace, nullptr));
  nlohmann::json b = twin_to_json(from_capture, run_twin(from_capture, nullptr));
  b["topology"] = a["topology"];
  EXPECT_EQ(a, b);
  EXPECT_GT(a["runs"]["edge"]["commands_sent"].get<int>(), 1000);
}

TEST(Twin, LossOnTheNetworkStallsTheBaselineNotTheEdge) {
  // Every frame on the network is lost: the edge loop never crosses it, the operator never
  // hears of the tilt.
  const Topology t = parse(exact_topology("", R"({"delay_us": 50, "loss": 0.999999})"));
  const TwinResult r = run_twin(t, nullptr);
  EXPECT_EQ(r.find(TwinVariant::edge)->events[0].corrected_ns, 750'460u);
  EXPECT_FALSE(r.find(TwinVariant::operator_baseline)->events[0].corrected_ns);
  EXPECT_FALSE(r.find(TwinVariant::edge)->events[0].operator_told_ns);
}

TEST(Twin, AnEmptyGripIsReportedToTheOperatorAndNeverCorrected) {
  Topology t = parse(exact_topology());
  t.robot_host.events[0].grip = GripPose{GripState::empty, 0, 0};
  const TwinResult result = run_twin(t, nullptr);  // held: find() points into it
  const TwinRun& edge = *result.find(TwinVariant::edge);
  EXPECT_FALSE(edge.events[0].corrected_ns);
  EXPECT_EQ(edge.events[0].operator_told_ns, 700'000u + 100'240u);
  EXPECT_EQ(edge.corrections_received, 0u);
}

TEST(TwinCli, AnalyzeOnTheRobotHostCaptureGivesTheSummarysLoopFigures) {
  ScratchDir dir;
  const auto out = dir / "twin";
  const auto r = run_edgep4({"twin", source_path("examples/topology-lab.json").string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Pose-correction loop"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& twin_loop = summary["runs"]["edge"]["loop"];
  const auto a = run_edgep4({"analyze", "--quiet", (out / "edge-host-robot.pcap").string(), "--json", "-"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto analyzed = nlohmann::json::parse(a.out)["loop"];
  ASSERT_GT(twin_loop["matched"].get<int>(), 0);
  for (const char* k : {"feedback", "corrections", "matched"}) EXPECT_EQ(analyzed[k], twin_loop[k]) << k;
  for (const char* k : {"count", "min", "p50", "p90", "p99", "max", "mean"})
    EXPECT_EQ(analyzed["delay_ns"][k], twin_loop["delay_ns"][k]) << k;
}

TEST(TwinCli, TheSameTopologyGivesByteIdenticalOutputs) {
  ScratchDir dir;
  const std::string topo = source_path("examples/topology-wan.json").string();
  ASSERT_EQ(run_edgep4({"twin", topo, "-o", (dir / "a").string(), "--html", (dir / "a.html").string()}).exit_code, 0);
  ASSERT_EQ(run_edgep4({"twin", topo, "-o", (dir / "b").string(), "--html", (dir / "b.html").string()}).exit_code, 0);
  for (const char* f : {"summary.json", "edge-host-robot.pcap", "edge-link-network.pcap",
                        "operator_baseline-host-operator.pcap", "no_suppression-link-network.pcap"})
    EXPECT_EQ(slurp(dir / "a" / f), slurp(dir / "b" / f)) << f;
  EXPECT_EQ(slurp(dir / "a.html"), slurp(dir / "b.html"));
}

TEST(TwinCli, TheHtmlTimelineShowsTheSummarysEventTimes) {
  ScratchDir dir;
  const auto r = run_edgep4({"twin", source_path("examples/topology-lab.json").string(), "--json",
                             (dir / "s.json").string(), "--html", (dir / "t.html").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(slurp(dir / "s.json"));
  const std::string html = slurp(dir / "t.html");
  std::size_t svgs = 0;
  for (auto p = html.find("<svg "); p != std::string::npos; p = html.find("<svg ", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 3u);  // tilt, corrections, network traffic
  const auto& first = summary["runs"]["edge"]["events"][0];
  ASSERT_TRUE(first["corrected_after_ns"].is_number());
  // The text report and the page format the same figure the same way.
  const double ns = first["corrected_after_ns"].get<double>();
  const std::string shown = fmt::format("{:.2f} µs", ns / 1e3);
  EXPECT_NE(html.find(shown), std::string::npos) << shown;
  EXPECT_NE(r.out.find(shown), std::string::npos) << shown;
  EXPECT_EQ(html.find(" src="), std::string::npos);  // nothing fetched: no scripts, images or frames
  EXPECT_EQ(html.find("stylesheet"), std::string::npos);
}

TEST(TwinCli, BadTopologiesNameTheFileFieldAndValue) {
  ScratchDir dir;
  auto run_with = [&](const std::string& text) {
    testing::write_text(dir / "t.json", text);
    std::filesystem::copy(source_path("examples/tasks-operator.json"), dir / "tasks-operator.json",
                          std::filesystem::copy_options::skip_existing);
    std::filesystem::copy(source_path("examples/tasks-robot.json"), dir / "tasks-robot.json",
                          std::filesystem::copy_options::skip_existing);
    std::filesystem::copy(source_path("examples/fsr-5x3.table.json"), dir / "fsr-5x3.table.json",
                          std::filesystem::copy_options::skip_existing);
    return run_edgep4({"twin", (dir / "t.json").string(), "-o", (dir / "out").string()});
  };
  std::string text = exact_topology();
  auto bad = text;
  bad.replace(bad.find("\"delay_us\": 50"), 14, "\"delay_us\": -5");
  auto r = run_with(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("links.network.delay_us"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-5"), std::string::npos) << r.err;

  bad = text;
  bad.replace(bad.find("\"tilt_deg\""), 10, "\"tilt_dge\"");
  r = run_with(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("tilt_dge"), std::string::npos) << r.err;

  // A command capture holding the robot's own feedback is refused at load, by frame.
  {
    Topology lab = load_topology(source_path("examples/topology-lab.json"));
    OutputDirectory out(dir / "lab", "twin", "--out");
    run_twin(lab, &out);
    out.commit();
  }
  bad = text;
  bad.replace(bad.find(R"("trace": {"task": "spiral", "jitter_us": 0})"),
              std::string(R"("trace": {"task": "spiral", "jitter_us": 0})").size(),
              "\"capture\": \"" + (dir / "lab" / "edge-host-robot.pcap").string() + "\"");
  r = run_with(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("field 'operator.capture'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 1: task id 2 is the robot's feedback tid"), std::string::npos) << r.err;

  bad = text;
  bad.replace(bad.find("\"feedback_hz\": 1000"), 19, "\"feedback_hz\": 1000, \"tid\": 9");
  r = run_with(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("binds it on its robot port 1 to nothing, not to a pose_correction binding"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace edgep4
