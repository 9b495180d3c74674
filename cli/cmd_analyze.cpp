// edgep4 analyze: telemetry captures -> latency and traffic reports. The work is in
// lib/analyzer.* (one pass, fixed memory) and lib/analysis_*.cpp (the printers).
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include "report_output.h"
#include "analyze_config.h"
#include "analyzer.h"
#include "output_file.h"
#include "path_roles.h"
#include "commands.h"
#include "error.h"
#include "fsr_cell_inference.h"
#include "json_input.h"
#include "pcap_io.h"

namespace edgep4::cli {

namespace {

struct AnalyzeOptions {
  std::string config;
  std::string json;
  std::string csv;
  std::string html;
  std::string before;
  bool quiet = false;
  std::vector<std::string> captures;
};

// Progress lines on stderr at most once a second, plus one line per finished capture.
class ProgressPrinter {
 public:
  void operator()(const Progress& p) {
    const auto now = std::chrono::steady_clock::now();
    const double mb = static_cast<double>(p.bytes) / 1e6;
    if (p.done) {
      std::cerr << fmt::format("analyze: {}: {} frames, {:.1f} MB\n", *p.capture, p.frames, mb);
      return;
    }
    if (now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    std::cerr << fmt::format("analyze: {}: {} frames, {:.1f} of {:.1f} MB ...\n", *p.capture, p.frames, mb,
                             static_cast<double>(p.file_size) / 1e6);
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

int run_analyze(const AnalyzeOptions& o) {
  AnalyzeConfig config = o.config.empty() ? AnalyzeConfig{} : load_analyze_config(o.config);
  if (!o.before.empty() && o.captures.size() != 1)
    throw InputError(fmt::format("--before {}: pairs with exactly one CAPTURE (the capture after suppression), got {}",
                                 o.before, o.captures.size()));
  auto to_stdout = [](const std::string& p) { return p == "-" || p == "/dev/stdout"; };
  const bool stdout_taken = to_stdout(o.json) || to_stdout(o.csv) || to_stdout(o.html);
  PathRoles roles;
  roles.input(o.config, "--config").input(o.before, "--before");
  for (const auto& c : o.captures) roles.input(c, "CAPTURE");
  roles.output_file(o.json, "--json").output_file(o.csv, "--csv").output_file(o.html, "--html");
  roles.check();

  // Open everything first: a missing or damaged file, or an output that cannot be created,
  // is reported before any work is done; then every output is written and synced before
  // any replaces its old file (commit_together).
  std::vector<std::unique_ptr<PcapReader>> readers;
  for (const auto& c : o.captures) readers.push_back(std::make_unique<PcapReader>(c));
  std::unique_ptr<PcapReader> before;
  if (!o.before.empty()) before = std::make_unique<PcapReader>(o.before);

  // Without fsr_cells in the config, the first frames of every capture tell it.
  std::vector<std::unique_ptr<PrefetchedSource>> ahead;
  std::vector<FrameSource*> sources;
  for (auto& r : readers) sources.push_back(r.get());
  FrameSource* before_source = before.get();
  if (config.fsr_cells_from != "config") {
    constexpr std::size_t kFramesAhead = 256, kBytesAhead = 1u << 20;  // per capture: RSS stays small
    std::vector<const PrefetchedSource*> looked_at;
    for (auto*& s : sources) {
      ahead.push_back(std::make_unique<PrefetchedSource>(*s, kFramesAhead, kBytesAhead));
      s = ahead.back().get();
      looked_at.push_back(ahead.back().get());
    }
    if (before_source) {
      ahead.push_back(std::make_unique<PrefetchedSource>(*before_source, kFramesAhead, kBytesAhead));
      before_source = ahead.back().get();
      looked_at.push_back(ahead.back().get());
    }
    if (const auto told = infer_fsr_cells(looked_at, config.decode.udp_ports, config.decode.fsr_cells); told.inferred) {
      config.decode.fsr_cells = *told.cells;
      config.fsr_cells_from = "frames";
    }
  }

  std::optional<OutputFile> json;
  if (!o.json.empty()) json.emplace(o.json, "--json");
  std::optional<OutputFile> html;
  if (!o.html.empty()) html.emplace(o.html, "--html");
  Analyzer analyzer(config);
  std::optional<FrameCsvWriter> csv;
  if (!o.csv.empty()) {
    csv.emplace(o.csv, "--csv");
    analyzer.on_frame([&csv](const FrameRecord& r) { csv->write(r); });
  }
  ProgressPrinter progress;
  if (!o.quiet) analyzer.on_progress([&progress](const Progress& p) { progress(p); });

  if (before) {
    analyzer.add_capture_pair(*before_source, o.before, *sources[0], o.captures[0]);
  } else {
    for (std::size_t i = 0; i < sources.size(); ++i) analyzer.add_capture(*sources[i], o.captures[i]);
  }
  const AnalysisReport report = analyzer.finish();

  if (report.decoded_frames == 0)
    std::cerr << "edgep4: warning: no EdgeP4 frames matched in any capture; the report is empty\n";
  if (json) json->write(json_text(analysis_to_json(report)));
  if (html) html->write(render_analysis_html(report));
  commit_together({csv ? &csv->file() : nullptr, json ? &*json : nullptr, html ? &*html : nullptr});
  // The text report is the main output when no other takes stdout: a failed write is an
  // error, not a lost report (run_guarded checks the flush).
  if (!stdout_taken) std::cout << render_analysis_text(report);
  return 0;
}

}  // namespace

void add_analyze(CLI::App& app, Runner& run) {
  auto* cmd = app.add_subcommand("analyze", "Telemetry captures -> switch residence, pose-correction loop, tremor "
                                            "traffic and stream health reports");
  auto o = std::make_shared<AnalyzeOptions>();
  cmd->add_option("--config", o->config, "JSON: udp_ports, fsr_cells, clock, captures, port_classes, ... "
                                         "(analyze.md in the documentation)");
  cmd->add_option("--json", o->json, "write every figure as JSON (schema edgep4.analyze/1); '-' for stdout");
  cmd->add_option("--csv", o->csv, "write one row per decoded frame; '-' for stdout");
  cmd->add_option("--html", o->html, "write a self-contained HTML page with SVG plots; '-' for stdout");
  cmd->add_option("--before", o->before,
                  "capture taken before tremor suppression: count discarded commands exactly against CAPTURE");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->add_option("captures", o->captures, "pcap or pcapng captures (Ethernet)")->required();
  set_example(cmd, "edgep4 analyze --before hold.pcap sim-operator/port-1.pcap --json report.json");
  cmd->callback([&run, o] { run = [o] { return run_analyze(*o); }; });
}

}  // namespace edgep4::cli
