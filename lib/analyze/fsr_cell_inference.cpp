#include "fsr_cell_inference.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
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

FsrCellCount infer_fsr_cells(std::span<const PrefetchedSource* const> captures, const std::vector<std::uint16_t>& udp_ports,
                             unsigned default_cells) {
  // The readings of each capture's frames, with how many frames had them.
  std::vector<std::pair<std::string, std::map<Readings, std::uint64_t>>> seen;
  FsrCellCount out;
  for (const PrefetchedSource* c : captures) {
    std::map<Readings, std::uint64_t> readings;
    for (const auto& h : c->ahead()) {
      UdpFrameView v;
      if (parse_udp_frame(h.bytes, v) != FrameStatus::ok) continue;
      if (std::find(udp_ports.begin(), udp_ports.end(), v.dst_port) == udp_ports.end()) continue;
      const Readings r = readings_of(std::span(h.bytes).subspan(v.payload_offset, v.payload_length));
      if (!r.plain && !r.with_telemetry) continue;
      ++readings[r];
      ++out.frames;
    }
    if (!readings.empty()) seen.emplace_back(std::filesystem::path(c->name()).filename().string(), std::move(readings));
  }
  if (seen.empty()) return out;
  // How many frames each count fits; a frame that fits two counts its telemetry reading
  // (ranked first on a tie).
  std::map<unsigned, std::uint64_t> fits, fits_with_telemetry;
  for (const auto& [file, readings] : seen)
    for (const auto& [r, n] : readings) {
      if (r.plain) fits[*r.plain] += n;
      if (r.with_telemetry && r.with_telemetry != r.plain) {
        fits[*r.with_telemetry] += n;
        fits_with_telemetry[*r.with_telemetry] += n;
      }
    }
  if (fits[default_cells] == out.frames) {
    out.cells = default_cells;  // nothing to infer: the default reads every frame
    out.inferred = false;
    return out;
  }
  std::vector<std::pair<unsigned, std::uint64_t>> ranked(fits.begin(), fits.end());
  std::stable_sort(ranked.begin(), ranked.end(), [&](const auto& a, const auto& b) {
    if (a.second != b.second) return a.second > b.second;
    return fits_with_telemetry[a.first] > fits_with_telemetry[b.first];
  });
  // A count is taken where it reads all but a stray frame in a hundred: the rest stay
  // bad_payload_length in the report. Two arrays mixed in a capture are refused.
  const bool clear = ranked.front().second * 100 >= out.frames * 99 &&
                     (ranked.size() == 1 || ranked[1].second < ranked.front().second ||
                      fits_with_telemetry[ranked[1].first] < fits_with_telemetry[ranked.front().first]);
  if (clear) {
    out.cells = ranked.front().first;
    out.inferred = true;
    return out;
  }
  std::string counts;
  for (const auto& [file, readings] : seen) {
    std::string of_file;
    for (const auto& [r, n] : readings) of_file += fmt::format("{}{} fit {}", of_file.empty() ? "" : ", ", n, describe(r));
    counts += fmt::format("{}{}: {}", counts.empty() ? "" : "; ", file, of_file);
  }
  std::string ports;
  for (auto p : udp_ports) ports += fmt::format("{}{}", ports.empty() ? "" : ",", p);
  throw InputError(fmt::format("the EdgeP4 frames (UDP destination port {}) do not tell one FSR cell count: {}; give "
                               "fsr_cells in --config",
                               ports, counts));
}

}  // namespace edgep4
