#include "fsr_cell_inference.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "bytes.h"
#include "error.h"
#include "frame.h"
#include "wire_format.h"

namespace edgep4 {

PrefetchedSource::PrefetchedSource(FrameSource& inner, std::size_t max_frames, std::size_t max_bytes) : inner_(inner) {
  CapturedFrame f;
  std::size_t bytes = 0;
  while (ahead_.size() < max_frames && bytes < max_bytes && inner_.next(f)) {
    ahead_.push_back({f.timestamp_ns, f.original_length, {f.bytes.begin(), f.bytes.end()}});
    bytes += f.bytes.size();
  }
}

bool PrefetchedSource::next(CapturedFrame& frame) {
  if (ahead_.empty()) return inner_.next(frame);
  Held& h = ahead_.front();
  current_.swap(h.bytes);
  frame.timestamp_ns = h.timestamp_ns;
  frame.original_length = h.original_length;
  frame.bytes = current_;
  ahead_.pop_front();
  return true;
}

namespace {

// The cell counts one payload fits: without telemetry, and with it where its flags say so.
struct Readings {
  std::optional<unsigned> plain, with_telemetry;
  bool operator<(const Readings& o) const {
    return std::tie(plain, with_telemetry) < std::tie(o.plain, o.with_telemetry);
  }
};

std::optional<unsigned> cells_in(std::size_t metadata_bytes) {
  const unsigned fixed = wire::coordinate_metadata_bytes(0);
  if (metadata_bytes < fixed + 2 || (metadata_bytes - fixed) % 2 != 0) return std::nullopt;
  const auto cells = static_cast<unsigned>((metadata_bytes - fixed) / 2);
  if (cells > wire::kMaxFsrCells) return std::nullopt;
  return cells;
}

Readings readings_of(std::span<const std::uint8_t> payload) {
  Readings r;
  r.plain = cells_in(payload.size());
  if (payload.size() >= wire::kTelemetryBytes) {
    const auto* flags = payload.data() + payload.size() - wire::kTelemetryBytes +
                        wire::telemetry_field_offset(wire::TelemetryField::flags);
    if (wire::telemetry_version_of(load_be16(flags)) == wire::kTelemetryVersion)
      r.with_telemetry = cells_in(payload.size() - wire::kTelemetryBytes);
  }
  return r;
}

std::string describe(const Readings& r) {
  if (r.plain && r.with_telemetry) return fmt::format("{} cells (with telemetry) or {}", *r.with_telemetry, *r.plain);
  if (r.with_telemetry) return fmt::format("{} cells (with telemetry)", *r.with_telemetry);
  return fmt::format("{} cells", *r.plain);
}

}  // namespace

FsrCellCount infer_fsr_cells(std::span<const PrefetchedSource* const> captures, const std::vector<std::uint16_t>& udp_ports) {
  std::map<Readings, std::uint64_t> seen;  // the readings, with how many frames had them
  for (const PrefetchedSource* c : captures) {
    for (const auto& h : c->ahead()) {
      UdpFrameView v;
      if (parse_udp_frame(h.bytes, v) != FrameStatus::ok) continue;
      if (std::find(udp_ports.begin(), udp_ports.end(), v.dst_port) == udp_ports.end()) continue;
      const Readings r = readings_of(std::span(h.bytes).subspan(v.payload_offset, v.payload_length));
      if (r.plain || r.with_telemetry) ++seen[r];
    }
  }
  FsrCellCount out;
  if (seen.empty()) return out;
  // A count every frame fits; where a frame fits two, its telemetry reading is preferred.
  std::map<unsigned, std::uint64_t> fits;
  for (const auto& [r, n] : seen) {
    out.frames += n;
    if (r.plain) fits[*r.plain] += n;
    if (r.with_telemetry && r.with_telemetry != r.plain) fits[*r.with_telemetry] += n;
  }
  std::vector<unsigned> all;
  for (const auto& [cells, n] : fits)
    if (n == out.frames) all.push_back(cells);
  if (all.size() == 1) {
    out.cells = all.front();
    return out;
  }
  if (all.size() == 2) {
    // Every frame fits both counts: the telemetry reading, where every frame has the same.
    const auto& first = seen.begin()->first.with_telemetry;
    if (first && std::all_of(seen.begin(), seen.end(), [&](const auto& e) { return e.first.with_telemetry == first; })) {
      out.cells = *first;
      return out;
    }
  }
  std::string counts;
  for (const auto& [r, n] : seen) counts += fmt::format("{}{} fit {}", counts.empty() ? "" : "; ", n, describe(r));
  std::string ports;
  for (auto p : udp_ports) ports += fmt::format("{}{}", ports.empty() ? "" : ",", p);
  throw InputError(fmt::format("the EdgeP4 frames (UDP destination port {}) do not tell one FSR cell count: {}; give "
                               "fsr_cells in --config",
                               ports, counts));
}

}  // namespace edgep4
