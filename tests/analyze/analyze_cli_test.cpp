// edgep4 analyze end to end: captures with known telemetry through the real binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "analyze_captures.h"
#include "test_support.h"

using namespace edgep4;
using namespace edgep4::testing;
using nlohmann::json;

namespace {

constexpr std::uint64_t kMs = 1000000;

// 100 operator commands with residences 102, 104, ..., 300 ns (all exact in the histogram),
// 20 feedback frames at 120 ns and 10 pose-correction clones at 340 ns.
std::vector<TestFrame> switch_output_frames() {
  std::vector<TestFrame> frames;
  for (int k = 1; k <= 100; ++k) {
    TestFrame f;
    f.capture_ns = k * kMs;
    f.sid = static_cast<std::uint16_t>(k);
    f.x = static_cast<std::int16_t>(k * 100);  // 1 mm steps at 100 units/mm
    const std::uint64_t in = 1000000 + k * 1000;
    f.telemetry = telemetry_with(in, in + 100 + 2 * k, wire::TaskKind::tremor_suppression, 0, 0, 1);
    frames.push_back(f);
  }
  for (int k = 1; k <= 20; ++k) {
    TestFrame f;
    f.capture_ns = 200 * kMs + k * kMs;
    f.sid = static_cast<std::uint16_t>(500 + k);
    f.dst_port = 18008;
    f.telemetry = telemetry_with(5000, 5120, wire::TaskKind::pose_correction, 0, 1, 0);
    frames.push_back(f);
    if (k % 2 == 0) {
      f.capture_ns += 1000;
      f.telemetry = telemetry_with(5000, 5340, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
      frames.push_back(f);
    }
  }
  return frames;
}

json run_json(const std::vector<std::string>& args, const ScratchDir& dir, CommandResult* out = nullptr) {
  std::vector<std::string> all{"analyze", "--json", (dir / "report.json").string()};
  all.insert(all.end(), args.begin(), args.end());
  CommandResult r = run_edgep4(all);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (out) *out = r;
  return json::parse(slurp(dir / "report.json"));
}

const char* kPortConfig = R"({"udp_ports": [18007, 18008], "port_classes": {"18007": "operator_command", "18008": "robot_feedback"}})";

}  // namespace

TEST(AnalyzeCli, ResidencePercentilesPerClassAndPortPairAreExact) {
  ScratchDir dir;
  write_capture(dir / "switch.pcap", switch_output_frames());
  write_text(dir / "cfg.json", kPortConfig);
  json j = run_json({"--config", (dir / "cfg.json").string(), (dir / "switch.pcap").string()}, dir);
  EXPECT_EQ(j["schema"], "edgep4.analyze/1");
  EXPECT_EQ(j["decoded_frames"], 130);
  const json& op = j["residence"]["by_class"]["operator_command"]["residence_ns"];
  EXPECT_EQ(op["count"], 100);
  EXPECT_EQ(op["min"], 102);
  EXPECT_EQ(op["p50"], 200);   // rank 50
  EXPECT_EQ(op["p90"], 280);   // rank 90
  EXPECT_EQ(op["p99"], 298);   // rank 99
  EXPECT_EQ(op["p99_9"], 300); // rank 100
  EXPECT_EQ(op["max"], 300);
  EXPECT_DOUBLE_EQ(op["mean"].get<double>(), 201.0);
  EXPECT_NEAR(op["stddev"].get<double>(), 2 * std::sqrt((100.0 * 100.0 - 1) / 12.0), 1e-9);
  const json& fb = j["residence"]["by_class"]["robot_feedback"]["residence_ns"];
  EXPECT_EQ(fb["count"], 20);
  EXPECT_EQ(fb["p99_9"], 120);
  const json& cl = j["residence"]["by_class"]["pose_correction_clone"]["residence_ns"];
  EXPECT_EQ(cl["count"], 10);
  EXPECT_EQ(cl["p50"], 340);
  const json& pairs = j["residence"]["by_port_pair"];
  ASSERT_EQ(pairs.size(), 3u);  // sorted: 0->1, 1->0, 1->1
  EXPECT_EQ(pairs[0]["ingress_port"], 0);
  EXPECT_EQ(pairs[0]["egress_port"], 1);
  EXPECT_EQ(pairs[0]["residence_ns"]["count"], 100);
  EXPECT_EQ(pairs[1]["residence_ns"]["p50"], 120);
  EXPECT_EQ(pairs[2]["residence_ns"]["p50"], 340);
  // The histogram in JSON adds up to the count.
  std::uint64_t total = 0;
  for (const auto& bin : op["histogram"]) total += bin[2].get<std::uint64_t>();
  EXPECT_EQ(total, 100u);
}

TEST(AnalyzeCli, TextReportHasAlignedTablesWithUnits) {
  ScratchDir dir;
  write_capture(dir / "switch.pcap", switch_output_frames());
  write_text(dir / "cfg.json", kPortConfig);
  CommandResult r = run_edgep4({"analyze", "--config", (dir / "cfg.json").string(), (dir / "switch.pcap").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Switch residence time"), std::string::npos);
  // operator_command row: count 100, min 102 ns ... p50 200 ns, max 300 ns.
  const auto row = r.out.find("  operator_command");
  ASSERT_NE(row, std::string::npos) << r.out;
  const std::string line = r.out.substr(row, r.out.find('\n', row) - row);
  EXPECT_NE(line.find("102 ns"), std::string::npos) << line;
  EXPECT_NE(line.find("200 ns"), std::string::npos) << line;
  EXPECT_NE(line.find("300 ns"), std::string::npos) << line;
  EXPECT_NE(r.out.find("0 -> 1"), std::string::npos);
  // Progress line on stderr, silenced by --quiet.
  EXPECT_NE(r.err.find("130 frames"), std::string::npos) << r.err;
  CommandResult q = run_edgep4({"analyze", "--quiet", "--config", (dir / "cfg.json").string(), (dir / "switch.pcap").string()});
  EXPECT_EQ(q.exit_code, 0);
  EXPECT_EQ(q.err, "");
  EXPECT_EQ(q.out, r.out);  // deterministic
}

TEST(AnalyzeCli, EachClockFormatFromTheConfigIncludingWrap) {
  ScratchDir dir;
  struct Case {
    const char* clock;
    std::uint64_t in, out;
    std::uint64_t expect_ns;
  };
  const Case cases[] = {
      {R"({"format": "ns", "bits": 32})", 0xFFFFFF00u, 0x54u, 340},
      {R"({"format": "bmv2_us"})", (std::uint64_t{1} << 48) - 1, 2, 3000},
      {R"({"format": "agilio_mac"})", (std::uint64_t{0xFFFFFFFF} << 32) | 999999900u, 240, 340},
      {R"({"format": "agilio_me_ticks", "bits": 32})", 0xFFFFFFFEu, 12, 354},
      {R"({"format": "agilio_me_ticks", "me_clock_mhz": 800})", 1000, 1010, 200},
  };
  for (const auto& c : cases) {
    TestFrame f;
    f.telemetry = telemetry_with(c.in, c.out, wire::TaskKind::tremor_suppression);
    write_capture(dir / "one.pcap", {f});
    write_text(dir / "cfg.json", std::string(R"({"clock": )") + c.clock + "}");
    json j = run_json({"--quiet", "--config", (dir / "cfg.json").string(), (dir / "one.pcap").string()}, dir);
    EXPECT_EQ(j["residence"]["by_class"]["operator_command"]["residence_ns"]["p50"], c.expect_ns) << c.clock;
  }
  // Per-capture clocks: the same raw values read as bmv2 microseconds for one file only.
  TestFrame f;
  f.telemetry = telemetry_with(10, 13, wire::TaskKind::tremor_suppression);
  write_capture(dir / "bmv2.pcap", {f});
  write_capture(dir / "plain.pcap", {f});
  write_text(dir / "cfg.json", R"({"clock": {"format": "ns"}, "captures": {"bmv2.pcap": {"clock": {"format": "bmv2_us"}}}})");
  json j = run_json({"--config", (dir / "cfg.json").string(), (dir / "bmv2.pcap").string(), (dir / "plain.pcap").string()}, dir);
  const json& r = j["residence"]["by_class"]["operator_command"]["residence_ns"];
  EXPECT_EQ(r["min"], 3);
  EXPECT_EQ(r["max"], 3000);
  EXPECT_NE(j["captures"][0]["clock"].get<std::string>().find("bmv2_us"), std::string::npos);
}

// Rendered programs state their clock in telemetry.flags (bits 11..8): with no clock in the
// configuration, each frame is read with the clock it states; a configured clock wins.
TEST(AnalyzeCli, FramesThatStateTheirClockNeedNoConfiguration) {
  ScratchDir dir;
  using wire::TelemetryClockKind;
  TestFrame mac, us, plain;
  // Across a second boundary: 999 999 900 ns -> 1 s + 240 ns is 340 ns.
  mac.telemetry = telemetry_with((std::uint64_t{7} << 32) | 999999900u, (std::uint64_t{8} << 32) | 240u,
                                 wire::TaskKind::tremor_suppression, 0, 0, 1, TelemetryClockKind::agilio_mac);
  us.telemetry = telemetry_with(10, 13, wire::TaskKind::tremor_suppression, 0, 0, 1, TelemetryClockKind::bmv2_us);
  plain.telemetry = telemetry_with(10, 13, wire::TaskKind::tremor_suppression);  // unstated: ns by default
  write_capture(dir / "agilio.pcap", {mac});
  write_capture(dir / "mixed.pcap", {us, plain});

  json j = run_json({"--quiet", (dir / "agilio.pcap").string()}, dir);
  EXPECT_EQ(j["residence"]["by_class"]["operator_command"]["residence_ns"]["max"], 340);
  EXPECT_NE(j["captures"][0]["clock"].get<std::string>().find("agilio_mac"), std::string::npos) << j["captures"][0];
  EXPECT_NE(j["captures"][0]["clock"].get<std::string>().find("stated by the frames"), std::string::npos);

  j = run_json({"--quiet", (dir / "mixed.pcap").string()}, dir);
  const json& r = j["residence"]["by_class"]["operator_command"]["residence_ns"];
  EXPECT_EQ(r["min"], 3);
  EXPECT_EQ(r["max"], 3000);
  const std::string clock = j["captures"][0]["clock"];
  EXPECT_NE(clock.find("1 frames: bmv2_us"), std::string::npos) << clock;
  EXPECT_NE(clock.find("not stated by the frames"), std::string::npos) << clock;

  // A configured clock overrides: the MAC pair read as plain nanoseconds is ~4.3 s, which
  // is not a residence.
  write_text(dir / "cfg.json", R"({"clock": {"format": "ns"}})");
  j = run_json({"--quiet", "--config", (dir / "cfg.json").string(), (dir / "agilio.pcap").string()}, dir);
  EXPECT_EQ(j["captures"][0]["implausible_residence"], 1) << j["captures"][0];
}

TEST(AnalyzeCli, PoseCorrectionLoopMatchesFeedbackAndCorrectionBySid) {
  ScratchDir dir;
  std::vector<TestFrame> frames;
  for (int k = 0; k < 10; ++k) {
    TestFrame fb;  // the robot host sends feedback: no telemetry yet
    fb.capture_ns = k * kMs;
    fb.sid = static_cast<std::uint16_t>(40 + k);
    fb.dst_port = 18008;
    frames.push_back(fb);
    if (k < 6) {  // the switch corrects six of them; delays 50, 52, ... 60 us
      TestFrame c = fb;
      c.capture_ns += 50000 + 2000 * k;
      c.telemetry = telemetry_with(0, 300, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
      frames.push_back(c);
    }
  }
  TestFrame stray;  // a correction whose feedback the capture missed
  stray.capture_ns = 20 * kMs;
  stray.sid = 999;
  stray.dst_port = 18008;
  stray.telemetry = telemetry_with(0, 300, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
  frames.push_back(stray);
  write_capture(dir / "host2.pcap", frames);
  write_text(dir / "cfg.json", kPortConfig);
  json j = run_json({"--config", (dir / "cfg.json").string(), (dir / "host2.pcap").string()}, dir);
  const json& loop = j["loop"];
  EXPECT_EQ(loop["feedback"], 10);
  EXPECT_EQ(loop["corrections"], 7);
  EXPECT_EQ(loop["matched"], 6);
  EXPECT_EQ(loop["corrections_without_feedback"], 1);
  EXPECT_EQ(loop["delay_ns"]["min"], 50000);  // 50 us: bucket [49152, 65536) has width 256, 50000 % 256 = 80
  EXPECT_FALSE(loop["delay_ns"]["exact"].get<bool>());
  EXPECT_EQ(loop["delay_ns"]["max"], 60000);
  EXPECT_DOUBLE_EQ(loop["delay_ns"]["mean"].get<double>(), 55000.0);
  const auto p50 = loop["delay_ns"]["p50"].get<double>();  // true value 54 000 (rank 3)
  EXPECT_LE(p50, 54000);
  EXPECT_GT(p50, 54000 * (1 - 1.0 / 128));
}

TEST(AnalyzeCli, StreamHealthCountsGapsDuplicatesAndReorderAcrossTheWrap) {
  ScratchDir dir;
  std::vector<TestFrame> frames;
  const int sids[] = {65530, 65531, 65533, 65532, 65532, 65535, 0, 3, 1, 4};
  std::uint64_t t = 0;
  for (int s : sids) {
    TestFrame f;
    f.sid = static_cast<std::uint16_t>(s);
    f.capture_ns = t += kMs;
    frames.push_back(f);
  }
  write_capture(dir / "ops.pcap", frames);
  write_text(dir / "cfg.json", R"({"port_classes": {"18007": "operator_command"}})");
  json j = run_json({"--config", (dir / "cfg.json").string(), (dir / "ops.pcap").string()}, dir);
  ASSERT_EQ(j["streams"].size(), 1u);
  const json& s = j["streams"][0];
  EXPECT_EQ(s["class"], "operator_command");  // no telemetry: the port says it
  EXPECT_EQ(s["frames"], 10);
  EXPECT_EQ(s["expected"], 11);    // 65530 .. 4
  EXPECT_EQ(s["missing"], 2);      // 65534 and 2
  EXPECT_EQ(s["duplicates"], 1);   // second 65532
  EXPECT_EQ(s["reordered"], 2);    // 65532 after 65533, 1 after 3
  EXPECT_EQ(s["first_sid"], 65530);
  EXPECT_EQ(s["last_sid"], 4);
  EXPECT_EQ(s["interarrival_ns"]["count"], 9);
  // Every gap is 1 ms: the bucket's lower bound (999 424) is clamped to the exact min = max.
  EXPECT_EQ(s["interarrival_ns"]["p50"], 1000000u);
  // Tremor from SID gaps: 10 seen, 2 missing.
  ASSERT_EQ(j["tremor"].size(), 1u);
  EXPECT_EQ(j["tremor"][0]["discarded"], 2);
  EXPECT_EQ(j["tremor"][0]["discarded_method"], "sid_gaps");
}

TEST(AnalyzeCli, TremorBeforeAfterPairCountsDiscardsExactly) {
  ScratchDir dir;
  std::vector<TestFrame> before, after;
  // 1000 commands at 1 kHz moving 0.1 mm per step in x; suppression passes every 10th and
  // drops the last 5 entirely (which SID gaps cannot see).
  for (int k = 0; k < 1000; ++k) {
    TestFrame f;
    f.sid = static_cast<std::uint16_t>(65000 + k);  // crosses the SID wrap
    f.capture_ns = k * kMs;
    f.x = static_cast<std::int16_t>(k * 10);
    before.push_back(f);
    if (k % 10 == 0 && k < 995) {
      f.capture_ns += 30000;
      f.telemetry = telemetry_with(0, 200, wire::TaskKind::tremor_suppression);
      after.push_back(f);
    }
  }
  write_capture(dir / "before.pcap", before);
  write_capture(dir / "after.pcap", after);
  json j = run_json({"--before", (dir / "before.pcap").string(), (dir / "after.pcap").string()}, dir);
  ASSERT_EQ(j["tremor"].size(), 1u);
  const json& t = j["tremor"][0];
  EXPECT_EQ(t["seen"], 100);
  EXPECT_EQ(t["discarded_method"], "before_after");
  EXPECT_EQ(t["discarded"], 900);
  EXPECT_EQ(t["discarded_exact"], 900);
  EXPECT_EQ(t["discarded_sid_gaps"], 891);  // 99 gaps of 9; the tail of 9 after the last pass is invisible
  EXPECT_EQ(t["after_not_in_before"], 0);
  EXPECT_EQ(t["before"]["seen"], 1000);
  EXPECT_DOUBLE_EQ(t["reduction_pct"].get<double>(), 90.0);
  EXPECT_DOUBLE_EQ(t["duration_s"].get<double>(), 1.0);  // 1000 SIDs x 1 ms
  const double frame = t["frame_bytes"].get<double>();
  EXPECT_EQ(frame, 122);  // 94-byte command + 24-byte telemetry + 4-byte FCS
  EXPECT_DOUBLE_EQ(t["rate_kbps"].get<double>(), 100 * 122 * 8 / 1.0 / 1000);
  EXPECT_DOUBLE_EQ(t["before"]["rate_kbps"].get<double>(), 1000 * 98 * 8 / 1.0 / 1000);
  EXPECT_NEAR(t["drawing_length_mm"].get<double>(), 99.0, 1e-9);  // passes at k = 0, 10, ..., 990: 99 steps of 1 mm
  EXPECT_NEAR(t["before"]["drawing_length_mm"].get<double>(), 99.9, 1e-9);
  EXPECT_EQ(t["trajectory_xy_mm"].size(), 100u);
  EXPECT_EQ(t["before"]["trajectory_xy_mm"].size(), 1000u);
}

TEST(AnalyzeCli, CsvHasOneRowPerDecodedFrame) {
  ScratchDir dir;
  auto frames = switch_output_frames();
  write_capture(dir / "switch.pcap", frames);
  write_text(dir / "cfg.json", kPortConfig);
  CommandResult r = run_edgep4({"analyze", "--quiet", "--config", (dir / "cfg.json").string(), "--csv",
                                (dir / "frames.csv").string(), (dir / "switch.pcap").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "frames.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 1 + frames.size());
  EXPECT_EQ(lines[0].rfind("capture,frame,capture_time_ns,", 0), 0u);
  // First row: operator command SID 1, residence 102 ns, x = 1 mm.
  const std::string& first = lines[1];
  EXPECT_NE(first.find(",1000000,118,1,1,1,0,operator_command,1,0,1,tremor_suppression,"), std::string::npos) << first;
  EXPECT_NE(first.find(",102,1,0,0"), std::string::npos) << first;
}

TEST(AnalyzeCli, UndecodableFramesAreCountedByReasonNotFatal) {
  ScratchDir dir;
  {
    PcapWriter w(dir / "mixed.pcap");
    TestFrame ok;
    w.write(1, test_frame_bytes(ok));
    TestFrame other_port;
    other_port.dst_port = 5353;
    w.write(2, test_frame_bytes(other_port));
    std::vector<std::uint8_t> runt(10, 0);
    w.write(3, runt);
    auto arp = test_frame_bytes(ok);
    arp[12] = 0x08, arp[13] = 0x06;
    w.write(4, arp);
    // UDP payload one byte short of coordinate_metadata: shrink the IPv4 and UDP lengths.
    auto shorty = build_udp_frame(FrameAddressing{}, std::vector<std::uint8_t>(51, 0));
    w.write(5, shorty);
    w.commit();
  }
  json j = run_json({(dir / "mixed.pcap").string()}, dir);
  const json& c = j["captures"][0];
  EXPECT_EQ(c["frames"], 5);
  EXPECT_EQ(c["decoded"], 1);
  EXPECT_EQ(c["undecodable"]["wrong_port"], 1);
  EXPECT_EQ(c["undecodable"]["truncated_ethernet"], 1);
  EXPECT_EQ(c["undecodable"]["not_ipv4"], 1);
  EXPECT_EQ(c["undecodable"]["short_payload"], 1);
}

TEST(AnalyzeCli, LoopMatchesAcrossSentAndReceivedCapturesInEitherOrder) {
  ScratchDir dir;
  std::vector<TestFrame> sent, received;
  for (int k = 0; k < 4; ++k) {
    TestFrame fb;
    fb.capture_ns = k * kMs;
    fb.sid = static_cast<std::uint16_t>(7 + k);
    sent.push_back(fb);  // no telemetry and no port class: unclassified, a frame the host sent
    TestFrame c = fb;
    c.capture_ns += 70000;
    c.telemetry = telemetry_with(0, 300, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
    received.push_back(c);
  }
  write_capture(dir / "sent.pcap", sent);
  write_capture(dir / "received.pcap", received);
  for (const auto& order : {std::vector<std::string>{"sent.pcap", "received.pcap"},
                            std::vector<std::string>{"received.pcap", "sent.pcap"}}) {
    json j = run_json({(dir / order[0]).string(), (dir / order[1]).string()}, dir);
    EXPECT_EQ(j["loop"]["matched"], 4) << order[0];
    EXPECT_EQ(j["loop"]["corrections_without_feedback"], 0);
    EXPECT_EQ(j["loop"]["delay_ns"]["p99_9"], 70000);
  }
}

namespace {

// A 200 s run at the robot host: feedback SIDs 0 .. 199 999 at 1 kHz (the 16-bit SID wraps
// three times), every 10th corrected 50 to 56 us later.
struct LoopRun {
  std::vector<TestFrame> sent, received, all;
};
LoopRun two_hundred_second_loop_run() {
  LoopRun run;
  for (std::uint64_t k = 0; k < 200000; ++k) {
    TestFrame fb;
    fb.capture_ns = k * kMs;
    fb.sid = static_cast<std::uint16_t>(k);
    run.sent.push_back(fb);
    run.all.push_back(fb);
    if (k % 10 != 0) continue;
    TestFrame c = fb;
    c.capture_ns += 50000 + 1000 * (k / 10 % 7);
    c.telemetry = telemetry_with(0, 300, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
    run.received.push_back(c);
    run.all.push_back(c);
  }
  return run;
}

}  // namespace

TEST(AnalyzeCli, LoopMatchesEveryCorrectionWhenARunOverSeveralSidWrapsIsSplitIntoCaptures) {
  ScratchDir dir;
  const LoopRun run = two_hundred_second_loop_run();
  write_capture(dir / "all.pcap", run.all);
  write_capture(dir / "sent.pcap", run.sent);
  write_capture(dir / "received.pcap", run.received);
  const auto half = std::partition_point(run.all.begin(), run.all.end(),
                                         [](const TestFrame& f) { return f.capture_ns < 100000 * kMs; });
  write_capture(dir / "first-100s.pcap", {run.all.begin(), half});
  write_capture(dir / "last-100s.pcap", {half, run.all.end()});

  const json one = run_json({"--quiet", (dir / "all.pcap").string()}, dir)["loop"];
  EXPECT_EQ(one["feedback"], 200000);
  EXPECT_EQ(one["corrections"], 20000);
  EXPECT_EQ(one["matched"], 20000);
  EXPECT_EQ(one["delay_ns"]["min"], 50000);
  EXPECT_EQ(one["delay_ns"]["max"], 56000);
  for (const auto& split : {std::vector<std::string>{"sent.pcap", "received.pcap"},
                            std::vector<std::string>{"received.pcap", "sent.pcap"},
                            std::vector<std::string>{"first-100s.pcap", "last-100s.pcap"}}) {
    const json loop = run_json({"--quiet", (dir / split[0]).string(), (dir / split[1]).string()}, dir)["loop"];
    EXPECT_EQ(loop["matched"], 20000) << split[0] << " " << split[1];
    EXPECT_EQ(loop, one) << split[0] << " " << split[1];
  }
}

// Issue 26: a 6x4 array's feedback at 125 Hz, captured at the robot host after the switch
// (telemetry on every frame), analyzed without a config. Every frame was bad_payload_length
// (the default is 15 cells) and the stream's jitter read 6.997 ms (SIDs x 1 ms for a clock).
TEST(AnalyzeCli, AnArrayOfAnotherSizeAndAnotherRateNeedNoConfig) {
  ScratchDir dir;
  std::vector<TestFrame> frames;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    TestFrame f;
    f.fsr_cells = 24;
    f.sid = static_cast<std::uint16_t>(k);
    f.capture_ns = 1700000000000000000ull + k * 8000000;
    f.telemetry = telemetry_with(k * 8000000, k * 8000000 + 2000, wire::TaskKind::pose_correction);
    frames.push_back(f);
  }
  write_capture(dir / "robot.pcap", frames);
  const json j = run_json({"--quiet", (dir / "robot.pcap").string()}, dir);
  EXPECT_EQ(j["config"]["fsr_cells"], 24);
  EXPECT_EQ(j["config"]["fsr_cells_from"], "frames");
  EXPECT_EQ(j["decoded_frames"], 1000);
  ASSERT_EQ(j["streams"].size(), 1u);
  EXPECT_EQ(j["streams"][0]["jitter_rfc3550_ns"], 0.0);
  EXPECT_EQ(j["streams"][0]["sender_period_ns"], 8000000.0);
  const auto text = run_edgep4({"analyze", "--quiet", (dir / "robot.pcap").string()});
  EXPECT_NE(text.out.find("24 FSR cells (from the frames' payload length)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("its SIDs advance every 8.000 ms, not every nominal 1.000 ms"), std::string::npos) << text.out;

  // Frames of two arrays: no count fits them all, and the message says which fit what.
  std::vector<TestFrame> mixed(frames.begin(), frames.begin() + 10);
  for (auto f : std::vector<TestFrame>(frames.begin(), frames.begin() + 5)) {
    f.fsr_cells = 15;
    f.telemetry.reset();
    mixed.push_back(f);
  }
  write_capture(dir / "mixed.pcap", mixed);
  const auto r = run_edgep4({"analyze", "--quiet", (dir / "mixed.pcap").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("do not tell one FSR cell count: mixed.pcap: 5 fit 15 cells, 10 fit 24 cells (with telemetry) or "
                       "36; give fsr_cells in --config"),
            std::string::npos)
      << r.err;
  // A stray frame among a hundred: the count the rest tell is taken, the stray one is not
  // decoded. And a capture the default reads is read with it, as before, and says nothing.
  std::vector<TestFrame> stray(frames.begin(), frames.begin() + 150);
  stray[70].fsr_cells = 14;
  write_capture(dir / "stray.pcap", stray);
  const json one_off = run_json({"--quiet", (dir / "stray.pcap").string()}, dir);
  EXPECT_EQ(one_off["config"]["fsr_cells"], 24);
  EXPECT_EQ(one_off["decoded_frames"], 149);
  std::vector<TestFrame> fifteen(frames.begin(), frames.begin() + 20);
  for (auto& f : fifteen) f.fsr_cells = 15;
  write_capture(dir / "fifteen.pcap", fifteen);
  const auto plain = run_edgep4({"analyze", "--quiet", (dir / "fifteen.pcap").string()});
  EXPECT_NE(plain.out.find(", 15 FSR cells\n"), std::string::npos) << plain.out;
  EXPECT_EQ(run_json({"--quiet", (dir / "fifteen.pcap").string()}, dir)["config"]["fsr_cells_from"], "default");
  // The config decides where it states the count.
  write_text(dir / "c.json", R"({"fsr_cells": 15})");
  const json stated = run_json({"--quiet", "--config", (dir / "c.json").string(), (dir / "mixed.pcap").string()}, dir);
  EXPECT_EQ(stated["config"]["fsr_cells_from"], "config");
  EXPECT_EQ(stated["decoded_frames"], 5);
}

// Issue 26: corrections come only on a crooked grip, so two may be further apart than half
// a SID wrap (32.8 s at 1 kHz). Two corrections 40 s apart, both 50 us after their feedback:
// the second once matched nothing (unwrapped against the first correction, it landed a wrap
// early), in one capture and in sent/received files read in either order.
TEST(AnalyzeCli, LoopMatchesTwoCorrectionsFortySecondsApart) {
  ScratchDir dir;
  std::vector<TestFrame> sent, received, all;
  for (std::uint64_t k = 0; k < 60000; ++k) {
    TestFrame fb;
    fb.capture_ns = k * kMs;
    fb.sid = static_cast<std::uint16_t>(k);
    sent.push_back(fb);
    all.push_back(fb);
    if (k != 5000 && k != 45000) continue;
    TestFrame c = fb;
    c.capture_ns += 50000;
    c.telemetry = telemetry_with(0, 300, wire::TaskKind::pose_correction, wire::kFlagClone, 1, 1);
    received.push_back(c);
    all.push_back(c);
  }
  write_capture(dir / "all.pcap", all);
  write_capture(dir / "sent.pcap", sent);
  write_capture(dir / "received.pcap", received);
  for (const auto& files : {std::vector<std::string>{"all.pcap"}, std::vector<std::string>{"sent.pcap", "received.pcap"},
                            std::vector<std::string>{"received.pcap", "sent.pcap"}}) {
    std::vector<std::string> args{"--quiet"};
    for (const auto& f : files) args.push_back((dir / f).string());
    const json loop = run_json(args, dir)["loop"];
    EXPECT_EQ(loop["corrections"], 2) << files[0];
    EXPECT_EQ(loop["matched"], 2) << files[0];
    EXPECT_EQ(loop["corrections_without_feedback"], 0) << files[0];
    EXPECT_EQ(loop["delay_ns"]["max"], 50000) << files[0];
  }
}

// The after capture started 40 s after the before capture (more than half a SID wrap at
// 1 kHz), and the before capture reordered two commands: every passed command is still found,
// and every other one counted as discarded once.
TEST(AnalyzeCli, TremorPairsWhenTheAfterCaptureStartsLaterAndTheBeforeCaptureReordered) {
  ScratchDir dir;
  std::vector<TestFrame> before, after;
  for (std::uint64_t k = 0; k < 60000; ++k) {
    TestFrame f;
    f.sid = static_cast<std::uint16_t>(k);
    f.capture_ns = k * kMs;
    before.push_back(f);
    if (k == 50101) std::swap(before[before.size() - 1], before[before.size() - 2]);  // 50101 before 50100
    if (k % 10 != 0 || k < 40000) continue;
    f.capture_ns += 30000;
    f.telemetry = telemetry_with(0, 200, wire::TaskKind::tremor_suppression);
    after.push_back(f);
  }
  write_capture(dir / "before.pcap", before);
  write_capture(dir / "after.pcap", after);
  const json t = run_json({"--quiet", "--before", (dir / "before.pcap").string(), (dir / "after.pcap").string()},
                          dir)["tremor"][0];
  EXPECT_EQ(t["discarded"], 60000 - 2000);
  EXPECT_EQ(t["after_not_in_before"], 0);
}

// Issue 26: 3 000 commands, of which every 10th passed, and after them one command the
// operator never sent (SID 40 000, more than half a wrap from the stream): it is counted as
// not in the before capture, and the discards stay exact (its 16-bit SID once read as a
// late arrival, which took one off the discards).
TEST(AnalyzeCli, TremorAnAfterCommandNotInTheBeforeCaptureIsCountedAsSuch) {
  ScratchDir dir;
  std::vector<TestFrame> before, after;
  for (std::uint64_t k = 0; k < 3000; ++k) {
    TestFrame f;
    f.sid = static_cast<std::uint16_t>(k);
    f.capture_ns = k * kMs;
    before.push_back(f);
    if (k % 10 != 0) continue;
    f.capture_ns += 30000;
    f.telemetry = telemetry_with(0, 200, wire::TaskKind::tremor_suppression);
    after.push_back(f);
  }
  TestFrame foreign = after.back();
  foreign.sid = 40000;
  foreign.capture_ns += kMs;
  after.push_back(foreign);
  write_capture(dir / "before.pcap", before);
  write_capture(dir / "after.pcap", after);
  const json t = run_json({"--quiet", "--before", (dir / "before.pcap").string(), (dir / "after.pcap").string()},
                          dir)["tremor"][0];
  EXPECT_EQ(t["discarded"], 2700);
  EXPECT_EQ(t["after_not_in_before"], 1);
}

namespace {

// The operator's 200 000 commands (SIDs wrap three times) and the 20 000 that suppression
// passed (every 10th), each with the frame of command `duplicated` in it twice when given;
// with `late`, that passed command arrives after the next one that passed.
struct TremorRun {
  std::vector<TestFrame> before, after;
};
TremorRun two_hundred_thousand_commands(std::optional<std::uint64_t> duplicated_before,
                                        std::optional<std::uint64_t> duplicated_after,
                                        std::optional<std::uint64_t> late = std::nullopt) {
  TremorRun run;
  for (std::uint64_t k = 0; k < 200000; ++k) {
    TestFrame f;
    f.sid = static_cast<std::uint16_t>(k);
    f.capture_ns = k * kMs;
    run.before.push_back(f);
    if (duplicated_before == k) run.before.push_back(f);
    if (k % 10 != 0) continue;
    f.capture_ns += 30000;
    f.telemetry = telemetry_with(0, 200, wire::TaskKind::tremor_suppression);
    run.after.push_back(f);
    if (duplicated_after == k) run.after.push_back(f);
    if (late && *late + 10 == k) std::swap(run.after.back(), run.after[run.after.size() - 2]);
  }
  return run;
}

}  // namespace

// The issue's case: one duplicated frame made the after stream match one SID wrap ahead
// from there on (186 552 discarded). A duplicate is one command captured twice: it neither
// takes a second before frame nor counts as a second discard; a late one was passed, not
// discarded.
TEST(AnalyzeCli, TremorBeforeAfterCountsEachCommandOnceWhenAFrameIsDuplicatedOrLate) {
  ScratchDir dir;
  struct Case {
    const char* what;
    std::optional<std::uint64_t> before, after, late;
  };
  const Case cases[] = {
      {"no duplicate", std::nullopt, std::nullopt, std::nullopt},
      {"a passed command twice in the after capture", std::nullopt, 100000, std::nullopt},
      {"a passed command twice in the before capture", 100000, std::nullopt, std::nullopt},
      {"a discarded command twice in the before capture", 100001, std::nullopt, std::nullopt},
      {"a passed command late in the after capture", std::nullopt, std::nullopt, 100000},
  };
  for (const auto& c : cases) {
    const TremorRun run = two_hundred_thousand_commands(c.before, c.after, c.late);
    write_capture(dir / "before.pcap", run.before);
    write_capture(dir / "after.pcap", run.after);
    const json t = run_json({"--quiet", "--before", (dir / "before.pcap").string(), (dir / "after.pcap").string()},
                            dir)["tremor"][0];
    EXPECT_EQ(t["discarded"], 180000) << c.what;
    EXPECT_EQ(t["after_not_in_before"], 0) << c.what;
  }
}
