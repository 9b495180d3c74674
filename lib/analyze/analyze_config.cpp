#include "analyze_config.h"

#include <fmt/format.h>

#include "json_input.h"

namespace edgep4 {

// No port classes by default: the paper (and our model) send commands and feedback on the
// same UDP port, so without telemetry only the configuration can tell them apart.
AnalyzeConfig::AnalyzeConfig() = default;

const TelemetryClock& AnalyzeConfig::clock_for(const std::filesystem::path& capture) const {
  for (const auto& [key, c] : capture_clocks)
    if (key == capture.string()) return c;
  for (const auto& [key, c] : capture_clocks)
    if (key == capture.filename().string()) return c;
  return clock;
}

std::optional<TelemetryClock> AnalyzeConfig::configured_clock_for(const std::filesystem::path& capture) const {
  for (const auto& [key, c] : capture_clocks)
    if (key == capture.string() || key == capture.filename().string()) return c;
  if (clock_configured) return clock;
  return std::nullopt;
}

namespace {

AnalyzeConfig parse_root(const JsonField& root) {
  root.expect_only_keys({"udp_ports", "fsr_cells", "clock", "captures", "port_classes", "nominal_period_us",
                         "max_residence_us", "scales"});
  AnalyzeConfig c;
  c.source = root.file();
  if (auto ports = root.find("udp_ports")) {
    c.decode.udp_ports.clear();
    for (const auto& p : ports->items()) c.decode.udp_ports.push_back(static_cast<std::uint16_t>(p.as_int(1, 65535)));
    if (c.decode.udp_ports.empty()) ports->fail("must list at least one port");
  }
  c.decode.fsr_cells = static_cast<unsigned>(root.get_int("fsr_cells", c.decode.fsr_cells, 0, wire::kMaxFsrCells));
  if (root.find("fsr_cells")) c.fsr_cells_from = "config";
  if (auto clock = root.find("clock")) {
    c.clock = parse_telemetry_clock(*clock);
    c.clock_configured = true;
  }
  if (auto captures = root.find("captures")) {
    for (const auto& key : captures->keys()) {
      const JsonField entry = captures->at(key);
      entry.expect_only_keys({"clock"});
      c.capture_clocks.emplace_back(key, parse_telemetry_clock(entry.at("clock")));
    }
  }
  if (auto classes = root.find("port_classes")) {
    c.classes.by_udp_dst_port.clear();
    for (const auto& key : classes->keys()) {
      const JsonField entry = classes->at(key);
      std::size_t used = 0;
      long port = -1;
      try {
        port = std::stol(key, &used);
      } catch (const std::exception&) {
      }
      if (used != key.size() || port < 1 || port > 65535) entry.fail("key must be a UDP port number 1..65535");
      auto cls = traffic_class_from_name(entry.as_string());
      if (!cls) entry.fail("unknown class (expected operator_command, robot_feedback, pose_correction_clone or unclassified)");
      c.classes.by_udp_dst_port.emplace_back(static_cast<std::uint16_t>(port), *cls);
    }
  }
  c.nominal_period_ns = static_cast<std::uint64_t>(root.get_int("nominal_period_us", 1000, 1, 60000000)) * 1000;
  c.max_residence_ns = static_cast<std::uint64_t>(root.get_int("max_residence_us", 1000000, 1, 3600000000)) * 1000;
  if (auto scales = root.find("scales")) c.scales = parse_scales(*scales);
  return c;
}

}  // namespace

AnalyzeConfig load_analyze_config(const std::filesystem::path& file) {
  return parse_root(JsonDocument::load(file).root());
}

AnalyzeConfig parse_analyze_config(const std::string& text, const std::string& name) {
  JsonDocument doc = JsonDocument::parse(text, name);
  return parse_root(doc.root());
}

}  // namespace edgep4
