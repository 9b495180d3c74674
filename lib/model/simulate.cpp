#include "simulate.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>

#include "json_input.h"
#include "output_directory.h"
#include "output_file.h"
#include "error.h"
#include "text_row.h"

namespace edgep4 {
namespace fs = std::filesystem;

SimulationInput parse_input_spec(const std::string& spec, const TaskConfig& config) {
  const auto colon = spec.rfind(':');
  if (colon != std::string::npos && colon + 1 < spec.size() && colon > 0) {
    const std::string tail = spec.substr(colon + 1);
    if (std::all_of(tail.begin(), tail.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      if (tail.size() > 5 || std::stoul(tail) > 0xFFFF)
        throw InputError(fmt::format("option --in = {}: port {} is not in 0..65535", spec, tail));
      return {spec.substr(0, colon), static_cast<std::uint16_t>(std::stoul(tail))};
    }
  }
  if (!config.default_ingress_port)
    throw InputError(fmt::format("option --in = {}: no ingress port; write --in {}:PORT or set "
                                 "default_ingress_port in {}",
                                 spec, spec, config.source));
  return {spec, *config.default_ingress_port};
}

// ---------------------------------------------------------------------------------------
double BindingStats::duration_s() const {
  if (frames < 2) return 0;
  const double span = static_cast<double>(last_ns - first_ns) * 1e-9;
  return span * static_cast<double>(frames) / static_cast<double>(frames - 1);
}

double BindingStats::data_rate_kbps() const {
  const double d = duration_s();
  return d > 0 ? static_cast<double>(egress_wire_bytes()) * 8 / d / 1000 : 0;
}

double BindingStats::traffic_reduction_percent() const {
  if (frames == 0) return 0;
  return 100.0 * static_cast<double>(counts.verdicts[static_cast<std::size_t>(Verdict::drop)]) /
         static_cast<double>(frames);
}

SimulationStats::SimulationStats(const TaskConfig& c) : unbound(c.scales) {
  bindings.reserve(c.bindings.size());
  for (std::size_t i = 0; i < c.bindings.size(); ++i) bindings.emplace_back(c.scales);
  for (std::uint16_t p : c.egress_ports()) ports[p];
}

void CountsByVerdict::add(const Decision& d) {
  ++verdicts[static_cast<std::size_t>(d.verdict)];
  if (d.reason == Reason::not_edgep4) ++by_frame_status[static_cast<std::size_t>(d.frame_status)];
  else ++by_reason[static_cast<std::size_t>(d.reason)];
}

std::map<std::string, std::uint64_t> CountsByVerdict::reasons() const {
  std::map<std::string, std::uint64_t> out;
  for (std::size_t i = 0; i < kReasonCount; ++i)
    if (by_reason[i]) out[std::string(reason_name(static_cast<Reason>(i), FrameStatus::ok))] = by_reason[i];
  for (std::size_t i = 0; i < kFrameStatusCount; ++i)
    if (by_frame_status[i]) out[std::string(frame_status_name(static_cast<FrameStatus>(i)))] = by_frame_status[i];
  return out;
}

void SimulationStats::add(const Decision& d, const IngressFrame& in, const FixedPointScales&) {
  ++frames;
  counts.add(d);
  for (const EgressFrame& e : d.emitted()) {
    PortStats& p = ports[e.port];
    ++p.frames;
    p.bytes += e.bytes.size();
  }
  if (!d.edgep4) {
    if (d.frame_status != FrameStatus::ok) ++not_edgep4;  // (a truncated capture was never parsed)
    return;
  }
  BindingStats& b = d.binding >= 0 ? bindings[static_cast<std::size_t>(d.binding)] : unbound;
  if (b.frames == 0) b.first_ns = in.timestamp_ns;
  b.last_ns = in.timestamp_ns;
  ++b.frames;
  b.counts.add(d);
  const CoordinateMetadata& m = *d.coordinates;
  b.input_path.add({m.x, m.y, m.z});
  for (const EgressFrame& e : d.emitted()) {
    ++b.egress_frames;
    b.egress_bytes += e.bytes.size();
    if (!e.clone) b.forwarded_path.add({m.x, m.y, m.z});
  }
}

// ---------------------------------------------------------------------------------------
namespace {

// One frame of look-ahead per input. Its bytes stay in the reader until that reader's next
// call, so the frame is processed before its input advances and is never copied.
struct Lookahead {
  InputSource input;
  bool has = false;
  CapturedFrame frame;

  void advance() { has = input.source->next(frame); }
};

}  // namespace

SimulationStats run_simulation(const TaskConfig& config, std::span<const InputSource> inputs, DecisionSink* sink,
                               const ProgressCallback& progress) {
  SimulationStats stats(config);
  stats.input_frames.assign(inputs.size(), 0);
  std::vector<Lookahead> heads;
  heads.reserve(inputs.size());
  for (const InputSource& in : inputs) {
    heads.push_back(Lookahead{in, false, {}});
    heads.back().advance();
  }
  SwitchModel model(config);
  constexpr std::uint64_t kProgressEvery = 1u << 16;
  for (std::uint64_t frame = 1;; ++frame) {
    std::size_t pick = heads.size();
    for (std::size_t i = 0; i < heads.size(); ++i)
      if (heads[i].has && (pick == heads.size() || heads[i].frame.timestamp_ns < heads[pick].frame.timestamp_ns))
        pick = i;
    if (pick == heads.size()) break;
    Lookahead& h = heads[pick];
    const IngressFrame in{h.frame.bytes, h.frame.original_length, h.frame.timestamp_ns, h.input.port};
    ++stats.input_frames[pick];
    const Decision& d = model.process(in);
    stats.add(d, in, config.scales);
    if (sink) sink->on_decision(frame, in, d);
    h.advance();
    if (progress && frame % kProgressEvery == 0) progress(frame);
  }
  return stats;
}

// ---------------------------------------------------------------------------------------
namespace {

class DirectorySink : public DecisionSink {
 public:
  DirectorySink(const TaskConfig& config, OutputDirectory& dir)
      : config_(config), dir_(dir), csv_(dir.create("decisions.csv")) {
    for (std::uint16_t p : config.egress_ports()) writer_for(p);
    csv_->write("frame,sid,tid,task,verdict,reason,binding,ingress_port,egress_ports,timestamp_ns\n");
  }

  void on_decision(std::uint64_t frame, const IngressFrame& in, const Decision& d) override {
    {
      // Rows are built in the sink's own buffer and written a megabyte at a time: appended
      // straight into the file's buffer they were ~50 % slower, the buffers having last
      // been read by the hashing thread on the other core.
      TextRow row(rows_);
      row << frame << ',';
      if (d.edgep4) row << d.sid << ',' << d.tid << ',' << task_kind_name(d.task) << ',';
      else row << ",,,";
      row << verdict_name(d.verdict) << ',' << reason_name(d.reason, d.frame_status) << ',';
      if (d.binding >= 0) row << config_.bindings[static_cast<std::size_t>(d.binding)].name;
      row << ',' << in.ingress_port << ',';
      bool first = true;
      for (const EgressFrame& e : d.emitted()) {
        if (!first) row << ';';
        row << e.port;
        first = false;
      }
      row << ',' << in.timestamp_ns << '\n';
    }
    if (rows_.size() >= kRowsPerWrite) {
      csv_->write(rows_);
      rows_.clear();
    }
    for (const EgressFrame& e : d.emitted()) writer_for(e.port).write(e.timestamp_ns, e.bytes);
  }

  void commit() {
    csv_->write(rows_);
    rows_.clear();
    csv_->commit();
    for (auto& [port, w] : writers_) w->commit();
  }

 private:
  PcapWriter& writer_for(std::uint16_t port) {
    auto it = writers_.find(port);
    if (it == writers_.end())
      it = writers_.emplace(port, std::make_unique<PcapWriter>(dir_.create(fmt::format("port-{}.pcap", port)))).first;
    return *it->second;
  }

  const TaskConfig& config_;
  OutputDirectory& dir_;
  static constexpr std::size_t kRowsPerWrite = 1 << 20;  // bytes
  std::unique_ptr<OutputFile> csv_;
  std::string rows_;
  std::map<std::uint16_t, std::unique_ptr<PcapWriter>> writers_;
};

double rounded(double v, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::round(v * f) / f;
}

nlohmann::json counts_json(const CountsByVerdict& c) {
  nlohmann::json v = nlohmann::json::object();
  for (Verdict x : {Verdict::forward, Verdict::drop, Verdict::clone})
    v[std::string(verdict_name(x))] = c.verdicts[static_cast<std::size_t>(x)];
  return {{"verdicts", v}, {"reasons", c.reasons()}};
}

nlohmann::json binding_json(const BindingStats& b) {
  nlohmann::json j = counts_json(b.counts);
  j["frames"] = b.frames;
  j["first_ns"] = b.first_ns;
  j["last_ns"] = b.last_ns;
  j["duration_s"] = rounded(b.duration_s(), 6);
  j["egress_frames"] = b.egress_frames;
  j["egress_bytes"] = b.egress_bytes;
  j["egress_wire_bytes"] = b.egress_wire_bytes();
  j["data_rate_kbps"] = rounded(b.data_rate_kbps(), 3);
  j["traffic_reduction_percent"] = rounded(b.traffic_reduction_percent(), 3);
  j["input_path_mm"] = rounded(b.input_path.length_mm(), 3);
  j["forwarded_path_mm"] = rounded(b.forwarded_path.length_mm(), 3);
  return j;
}

std::uint64_t sent(const CountsByVerdict& c) {
  return c.verdicts[static_cast<std::size_t>(Verdict::forward)] + c.verdicts[static_cast<std::size_t>(Verdict::clone)];
}

}  // namespace

nlohmann::json simulation_summary_json(const TaskConfig& config, const std::vector<SimulationInput>& inputs,
                                       const SimulationStats& stats) {
  nlohmann::json j = counts_json(stats.counts);
  j["tasks"] = config.source;
  j["frames"] = stats.frames;
  j["not_edgep4"] = stats.not_edgep4;
  nlohmann::json in = nlohmann::json::array();
  for (std::size_t i = 0; i < inputs.size(); ++i)
    in.push_back({{"file", inputs[i].file.string()},
                  {"port", inputs[i].port},
                  {"frames", i < stats.input_frames.size() ? stats.input_frames[i] : 0}});
  j["inputs"] = in;
  nlohmann::json ports = nlohmann::json::array();
  for (const auto& [port, p] : stats.ports)
    ports.push_back({{"port", port}, {"file", fmt::format("port-{}.pcap", port)}, {"frames", p.frames},
                     {"bytes", p.bytes}});
  j["ports"] = ports;
  nlohmann::json bindings = nlohmann::json::array();
  for (std::size_t i = 0; i < config.bindings.size(); ++i) {
    const TaskBinding& b = config.bindings[i];
    nlohmann::json e = binding_json(stats.bindings[i]);
    e["name"] = b.name;
    e["tid"] = b.task_id;
    e["task"] = task_kind_name(b.kind);
    e["ingress_port"] = b.ingress_port ? nlohmann::json(*b.ingress_port) : nlohmann::json(nullptr);
    if (b.kind == wire::TaskKind::tremor_suppression) {
      e["threshold_mm"] = b.tremor.threshold_mm;
      e["threshold_units"] = b.tremor.threshold_units;
    }
    bindings.push_back(e);
  }
  j["bindings"] = bindings;
  j["unbound"] = binding_json(stats.unbound);
  j["latency_ns"] = {{"base", config.latency.base_ns},
                     {"tremor", config.latency.tremor_ns},
                     {"fsr_scan", config.latency.fsr_scan_ns},
                     {"clone_correct", config.latency.clone_correct_ns},
                     {"telemetry", config.latency.telemetry_ns}};
  return j;
}

std::string simulation_report(const TaskConfig& config, const SimulationStats& stats) {
  auto v = [](const CountsByVerdict& c, Verdict x) { return c.verdicts[static_cast<std::size_t>(x)]; };
  std::string s = fmt::format("frames {}: forward {}, drop {}, clone {}\n", stats.frames,
                              v(stats.counts, Verdict::forward), v(stats.counts, Verdict::drop),
                              v(stats.counts, Verdict::clone));
  s += "reasons:";
  for (const auto& [reason, n] : stats.counts.reasons()) s += fmt::format(" {} {}", reason, n);
  s += "\n";
  s += fmt::format("{:<16} {:>5} {:<18} {:>8} {:>8} {:>8} {:>8} {:>10} {:>10} {:>11} {:>11} {:>11}\n", "binding",
                   "tid", "task", "frames", "sent", "dropped", "clones", "frame_B", "kbps", "reduction_%",
                   "path_in_mm", "path_out_mm");
  auto row = [&](const std::string& name, const std::string& tid, std::string_view task, const BindingStats& b) {
    const double frame_bytes =
        b.egress_frames ? static_cast<double>(b.egress_wire_bytes()) / static_cast<double>(b.egress_frames) : 0;
    s += fmt::format("{:<16} {:>5} {:<18} {:>8} {:>8} {:>8} {:>8} {:>10.1f} {:>10.1f} {:>11.2f} {:>11.1f} {:>11.1f}\n",
                     name, tid, task, b.frames, sent(b.counts), v(b.counts, Verdict::drop), v(b.counts, Verdict::clone),
                     frame_bytes, b.data_rate_kbps(), b.traffic_reduction_percent(), b.input_path.length_mm(),
                     b.forwarded_path.length_mm());
  };
  for (std::size_t i = 0; i < config.bindings.size(); ++i) {
    const TaskBinding& b = config.bindings[i];
    row(b.name, std::to_string(b.task_id), task_kind_name(b.kind), stats.bindings[i]);
  }
  if (stats.unbound.frames) row("(unknown tid)", "-", "-", stats.unbound);
  if (stats.not_edgep4) s += fmt::format("not coordinate_metadata: {} frames (routed untouched)\n", stats.not_edgep4);
  return s;
}

SimulationStats simulate_to_directory(const TaskConfig& config, const std::vector<SimulationInput>& inputs,
                                      const fs::path& out_dir, std::ostream* progress) {
  std::vector<std::unique_ptr<PcapReader>> readers;
  std::vector<InputSource> sources;
  std::uint64_t total_bytes = 0;
  for (const SimulationInput& in : inputs) {
    readers.push_back(std::make_unique<PcapReader>(in.file));
    sources.push_back({readers.back().get(), in.port});
    total_bytes += readers.back()->file_size();
  }
  OutputDirectory dir(out_dir, "simulate", "--out");
  DirectorySink sink(config, dir);

  const auto start = std::chrono::steady_clock::now();
  auto last_report = start;
  ProgressCallback report;
  if (progress) {
    report = [&](std::uint64_t frames) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report < std::chrono::seconds(1)) return;
      last_report = now;
      std::uint64_t read = 0;
      for (const auto& r : readers) read += r->bytes_read();
      const double pct = total_bytes ? 100.0 * static_cast<double>(read) / static_cast<double>(total_bytes) : 0;
      *progress << fmt::format("simulate: {} frames ({:.0f} %)\n", frames, std::min(pct, 100.0)) << std::flush;
    };
  }
  SimulationStats stats = run_simulation(config, sources, &sink, report);
  sink.commit();
  dir.write_file("summary.json", json_text(simulation_summary_json(config, inputs, stats)));
  dir.commit();
  return stats;
}

BenchResult benchmark_model(const TaskConfig& config, const std::vector<SimulationInput>& inputs,
                            double min_seconds) {
  struct Held {
    std::vector<std::uint8_t> bytes;
    std::uint64_t ts;
    std::uint32_t len;
    std::uint16_t port;
  };
  std::vector<Held> frames;
  for (const SimulationInput& in : inputs) {
    PcapReader r(in.file);
    CapturedFrame f;
    while (r.next(f)) frames.push_back({{f.bytes.begin(), f.bytes.end()}, f.timestamp_ns, f.original_length, in.port});
  }
  std::stable_sort(frames.begin(), frames.end(), [](const Held& a, const Held& b) { return a.ts < b.ts; });
  BenchResult result;
  if (frames.empty()) return result;
  SwitchModel model(config);
  std::uint64_t sink = 0;  // keeps the work observable
  const auto start = std::chrono::steady_clock::now();
  do {
    for (const Held& h : frames) {
      const Decision& d = model.process(IngressFrame{h.bytes, h.len, h.ts, h.port});
      sink += d.egress_count;
    }
    result.frames += frames.size();
    ++result.passes;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (result.seconds < min_seconds);
  if (sink == 0 && result.frames == 0) result.seconds = 0;
  return result;
}

}  // namespace edgep4
