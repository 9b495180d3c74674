#pragma once
// Frame-by-frame comparison of what a target emitted on one port with what the reference
// model (`edgep4 simulate`) emitted there: same count, same order, every byte equal except
// the telemetry timestamps and the clock nibble of telemetry.flags, which are the target's
// own clock. Those are checked instead: the target states its clock, egress >= ingress.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "frame.h"
#include "wire_format.h"

namespace edgep4::testing {

// Offset of the telemetry header when `frame` is an EdgeP4 frame carrying one stamped by
// the model's clock (frames that pass untouched keep whatever telemetry they came with, and
// are compared byte for byte).
inline std::optional<std::size_t> model_telemetry_offset(const std::vector<std::uint8_t>& frame,
                                                         const DecodeOptions& options) {
  DecodedFrame d;
  if (decode_edgep4_frame(frame, options, d) != FrameStatus::ok || !d.has_telemetry) return std::nullopt;
  if (wire::telemetry_clock_of(d.telemetry.flags) != wire::TelemetryClockKind::ns) return std::nullopt;
  return d.udp.payload_offset + wire::coordinate_metadata_bytes(options.fsr_cells);
}

inline std::string describe_frame(const std::vector<std::uint8_t>& frame, const DecodeOptions& options) {
  DecodedFrame d;
  const auto status = decode_edgep4_frame(frame, options, d);
  if (status != FrameStatus::ok) return fmt::format("{} bytes, not EdgeP4 ({})", frame.size(), frame_status_name(status));
  return fmt::format("{} bytes, sid {} tid 0x{:04x} x {} y {} z {}{}", frame.size(), d.coordinates.sid, d.coordinates.tid,
                     d.coordinates.x, d.coordinates.y, d.coordinates.z,
                     d.has_telemetry ? fmt::format(" flags 0x{:04x}", d.telemetry.flags) : std::string());
}

struct PortComparison {
  std::size_t compared = 0, differing = 0;
  std::string report;  // the first differences, for the failure message
};

inline PortComparison compare_port(const std::vector<std::vector<std::uint8_t>>& model,
                                   const std::vector<std::vector<std::uint8_t>>& target, const DecodeOptions& options,
                                   wire::TelemetryClockKind target_clock, std::size_t show = 8) {
  PortComparison c;
  std::ostringstream out;
  if (model.size() != target.size()) out << "model sent " << model.size() << " frames, the target " << target.size() << "\n";
  const std::size_t n = std::min(model.size(), target.size());
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::uint8_t> m = model[i], t = target[i];
    std::string note;
    if (const auto at = model_telemetry_offset(m, options); at && t.size() == m.size()) {
      Telemetry tel;
      decode_telemetry(std::span<const std::uint8_t>(t).subspan(*at), tel);
      if (wire::telemetry_clock_of(tel.flags) != target_clock)
        note += fmt::format(" target clock nibble {} (expected {})", static_cast<unsigned>(wire::telemetry_clock_of(tel.flags)),
                            static_cast<unsigned>(target_clock));
      if (tel.egress_ts < tel.ingress_ts) note += fmt::format(" egress_ts {} < ingress_ts {}", tel.egress_ts, tel.ingress_ts);
      for (auto* f : {&m, &t}) {
        std::fill(f->begin() + static_cast<std::ptrdiff_t>(*at), f->begin() + static_cast<std::ptrdiff_t>(*at + 16), 0);
        (*f)[*at + 22] &= 0xF0;  // flags bits 11..8: the clock
      }
    }
    ++c.compared;
    if (m == t && note.empty()) continue;
    if (c.differing++ >= show) continue;
    out << "frame " << i << ": model " << describe_frame(model[i], options) << "; target "
        << describe_frame(target[i], options) << ";" << note;
    std::size_t listed = 0;
    for (std::size_t b = 0; b < std::min(m.size(), t.size()) && listed < 12; ++b)
      if (m[b] != t[b]) out << fmt::format(" @{}: {:02x}/{:02x}", b, m[b], t[b]), ++listed;
    out << "\n";
  }
  if (c.differing > show) out << "... " << c.differing - show << " more differing frames\n";
  c.report = out.str();
  if (model.size() != target.size()) ++c.differing;
  return c;
}

// Every egress port of the model compared with the target's (compare_port), and no frames on
// a port the model never sends to. `target` names the target in failure messages.
inline void expect_ports_match(const std::map<unsigned, std::vector<std::vector<std::uint8_t>>>& model,
                               const std::map<unsigned, std::vector<std::vector<std::uint8_t>>>& out,
                               const DecodeOptions& options, wire::TelemetryClockKind clock, const std::string& target) {
  for (const auto& [port, frames] : model) {
    const auto found = out.find(port);
    const auto cmp = compare_port(frames, found == out.end() ? std::vector<std::vector<std::uint8_t>>{} : found->second,
                                  options, clock);
    EXPECT_EQ(cmp.differing, 0u) << "egress port " << port << ": " << cmp.differing << " of " << frames.size()
                                 << " frames differ between simulate and " << target << "\n"
                                 << cmp.report;
  }
  for (const auto& [port, frames] : out)
    if (!model.count(port)) {
      EXPECT_TRUE(frames.empty()) << target << " sent " << frames.size() << " frames on port " << port;
    }
}

}  // namespace edgep4::testing
