#pragma once
// Configuration of `edgep4 analyze` (docs/analyze.md, "Configuration file").
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fixed_point.h"
#include "frame.h"
#include "telemetry_clock.h"
#include "traffic_class.h"

namespace edgep4 {

struct AnalyzeConfig {
  std::string source = "(defaults)";  // file it came from, for messages and the report
  DecodeOptions decode;               // UDP ports (destination) and FSR cell count
  // Where decode.fsr_cells came from: "config", else "frames" once the captures told it
  // (fsr_cell_inference.h), else "default".
  std::string fsr_cells_from = "default";
  ClassRules classes;
  // The clock of captures without their own entry. When the file sets none, each frame's
  // telemetry.flags says which clock it was stamped with, and `clock` (ns) is only the
  // fallback for frames that do not say.
  TelemetryClock clock;
  bool clock_configured = false;
  std::vector<std::pair<std::string, TelemetryClock>> capture_clocks;  // key: path as given, or file name
  std::uint64_t nominal_period_ns = 1000000;  // sender's SID period: the paper's 1 kHz
  std::uint64_t max_residence_ns = 1000000000;  // longer "residences" are counted as implausible
  FixedPointScales scales;

  AnalyzeConfig();
  const TelemetryClock& clock_for(const std::filesystem::path& capture) const;
  // The clock the configuration fixes for `capture`, if it fixes one.
  std::optional<TelemetryClock> configured_clock_for(const std::filesystem::path& capture) const;
};

AnalyzeConfig load_analyze_config(const std::filesystem::path& file);
AnalyzeConfig parse_analyze_config(const std::string& text, const std::string& name);

}  // namespace edgep4
