#pragma once
// Builds EdgeP4 captures with known telemetry for the analyze tests.
#include <filesystem>
#include <optional>
#include <vector>

#include "codec.h"
#include "frame.h"
#include "pcap_io.h"
#include "wire_format.h"

namespace edgep4::testing {

struct TestFrame {
  std::uint64_t capture_ns = 0;
  std::uint16_t sid = 0;
  std::uint16_t tid = 1;
  std::int16_t x = 0, y = 0, z = 0;
  std::uint16_t dst_port = wire::kDefaultUdpPort;
  std::optional<Telemetry> telemetry;
  unsigned fsr_cells = 15;
};

inline Telemetry telemetry_with(std::uint64_t ingress, std::uint64_t egress, wire::TaskKind kind,
                                std::uint16_t flags = 0, std::uint16_t in_port = 0, std::uint16_t out_port = 1,
                                wire::TelemetryClockKind clock = wire::TelemetryClockKind::unstated) {
  Telemetry t;
  t.ingress_ts = ingress;
  t.egress_ts = egress;
  t.packet_length = 94;
  t.ingress_port = in_port;
  t.egress_port = out_port;
  t.flags = wire::telemetry_flags(kind, flags, clock);
  return t;
}

inline std::vector<std::uint8_t> test_frame_bytes(const TestFrame& f) {
  CoordinateMetadata m;
  m.sid = f.sid;
  m.tid = f.tid;
  m.x = f.x, m.y = f.y, m.z = f.z;
  m.qw = 10000;
  m.fsr_count = f.fsr_cells;
  FrameAddressing a;
  a.dst_port = f.dst_port;
  return build_edgep4_frame(a, m, f.telemetry ? &*f.telemetry : nullptr);
}

inline void write_capture(const std::filesystem::path& file, const std::vector<TestFrame>& frames) {
  PcapWriter w(file);
  for (const auto& f : frames) w.write(f.capture_ns, test_frame_bytes(f));
  w.commit();
}

}  // namespace edgep4::testing
