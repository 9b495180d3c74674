#pragma once
// Printers of the AnalysisReport (one data model, several views) and the per-frame CSV.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "output_file.h"
#include "report.h"
#include "analyzer.h"

namespace edgep4 {

// Aligned tables with a unit on every number (the default output).
std::string render_analysis_text(const AnalysisReport& report);
// Schema "edgep4.analyze/1", documented in docs/analyze.md.
nlohmann::json analysis_to_json(const AnalysisReport& report);
// One self-contained page (inline SVG, no external resources).
std::string render_analysis_html(const AnalysisReport& report);

// {count, min, p50, ..., exact, histogram}: how every report writes a distribution.
nlohmann::json distribution_json(const DistributionSummary& d);

// "340 ns", "12.35 µs", "1.234 ms", "2.500 s".
std::string format_duration_ns(double ns);

// A capture's name as the reports show it: the file name without its directories.
std::string file_name(const std::string& path);

// " (from the frames' payload length)" where the FSR cell count was inferred, else "".
std::string fsr_cells_origin(const AnalysisReport& report);

// "port-1.pcap 10.0.0.2:18006 -> 10.0.0.1:18005: its SIDs advance every 8.000 ms, not every
// nominal 1.000 ms: ..." for a stream whose sender_period_ns is set.
std::string sender_period_note(const AnalysisReport& report, const StreamReport& stream);

// Why frames of a capture were not decoded or not timed: "short 3, wrong UDP port 12", or "".
std::string undecodable_reasons(const CaptureReport& capture);

// One row per decoded frame, written to a temporary file that appears on commit().
class FrameCsvWriter {
 public:
  // "-" is standard output; `option` names the flag in messages.
  explicit FrameCsvWriter(const std::filesystem::path& file, const std::string& option = "--csv");
  ~FrameCsvWriter();
  void write(const FrameRecord& record);
  OutputFile& file();  // to prepare() it together with other outputs
  void commit();
  std::uint64_t rows() const { return rows_; }
  static const char* header();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t rows_ = 0;
};

}  // namespace edgep4
