#pragma once
// What the live-switch tests (live_bmv2_test.cpp over Thrift, tests/p4runtime over P4Runtime)
// share: traffic replayed through a switch in a network namespace compared with `simulate`,
// and the tasks-file variants they switch between.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include "bmv2_files.h"
#include "frame_compare.h"
#include "pcap_io.h"
#include "target_workspace.h"
#include "test_support.h"
#include "wire_format.h"

namespace edgep4::testing {

inline std::vector<Frame> frames_of(const std::filesystem::path& pcap) {
  std::vector<Frame> out;
  PcapReader reader(pcap);
  CapturedFrame f;
  while (reader.next(f)) out.emplace_back(f.bytes.begin(), f.bytes.end());
  return out;
}

inline std::string edgep4_cmd(const std::vector<std::string>& args) {
  std::string line = shell_quote(EDGEP4_BINARY);
  for (const auto& a : args) {
    line += ' ';
    line += shell_quote(a);
  }
  return line;
}

// The tasks file with the tremor binding's threshold set to `mm`, and each text of `edits`
// (e.g. {"\"tid\": 1", "\"tid\": 6"}) replaced.
inline std::filesystem::path with_threshold(const TargetWorkspace& ws, double mm, const std::string& name,
                                            const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  std::string text = slurp(ws.tasks());
  std::vector<std::pair<std::string, std::string>> all = {{"\"threshold_mm\": 0.5", fmt::format("\"threshold_mm\": {}", mm)}};
  all.insert(all.end(), edits.begin(), edits.end());
  for (const auto& [from, to] : all) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::filesystem::path out = ws / name;
  write_text(out, text);
  return out;
}

// Replays `trace` into `send` (h0: the switch's port 0) and compares what arrives on `capture`
// with simulate's output on switch port `port` (h1 is port 1's far end).
inline void expect_traffic_equals_model(const VethNamespace& ns, const TargetWorkspace& ws,
                                        const std::filesystem::path& tasks, const std::filesystem::path& trace,
                                        const std::string& label, const std::string& send = "h0",
                                        const std::string& capture = "h1", int port = 1) {
  const std::filesystem::path sim = ws / (label + "-sim");
  const auto s = run_edgep4({"simulate", "--tasks", tasks.string(), "--in", trace.string(), "--out", sim.string()});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const std::filesystem::path got = ws / (label + "-h1.pcap");
  const auto r =
      run_shell(ns.in(edgep4_cmd({"replay", "--in", trace.string(), "-i", send, "--capture", capture, "-o", got.string()})));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto model = frames_of(sim / fmt::format("port-{}.pcap", port));
  const auto target = frames_of(got);
  ASSERT_FALSE(model.empty());
  DecodeOptions options{{wire::kDefaultUdpPort}, 15};
  const auto c = compare_port(model, target, options, wire::TelemetryClockKind::bmv2_us);
  EXPECT_EQ(c.differing, 0u) << label << ": " << c.report;
}

// `trace` with every x shifted by +100 mm (10 000 units), written to `out`: a trace that starts
// far from where the previous one ended, so a switch's tremor registers and a fresh model agree
// from its first frame.
inline void shift_x_by_100mm(const std::filesystem::path& trace, const std::filesystem::path& out) {
  auto frames = frames_of(trace);
  PcapReader reader(trace);
  std::vector<std::uint64_t> times;
  CapturedFrame f;
  while (reader.next(f)) times.push_back(f.timestamp_ns);
  PcapWriter w(out);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    DecodedFrame dec;
    ASSERT_EQ(decode_edgep4_frame(frames[i], DecodeOptions{{wire::kDefaultUdpPort}, 15}, dec), FrameStatus::ok);
    const std::size_t x = dec.udp.payload_offset + wire::coordinate_field_offset(wire::CoordField::x);
    const auto v = static_cast<std::uint16_t>((frames[i][x] << 8 | frames[i][x + 1]) + 10000);
    frames[i][x] = static_cast<std::uint8_t>(v >> 8);
    frames[i][x + 1] = static_cast<std::uint8_t>(v);
    w.write(times[i], frames[i]);
  }
  w.commit();
}

}  // namespace edgep4::testing
