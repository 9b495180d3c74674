#pragma once
// edgep4 simulate: captures through the reference model (lib/model/switch_model.h), with the
// outputs a testbed run would give: one capture per egress port, a decision log, and
// per-binding statistics (the paper's Table 2/3 columns). The model itself does no I/O;
// this layer reads, merges, writes and counts.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pcap_io.h"
#include "switch_model.h"
#include "task_config.h"
#include "trajectory.h"

namespace edgep4 {

// One input capture and the switch port its frames arrive on.
struct SimulationInput {
  std::filesystem::path file;
  std::uint16_t port = 0;
};

// "FILE[:PORT]": when the text after the last ':' is a decimal number it is the ingress
// port; otherwise the whole text is the file and the port is config.default_ingress_port
// (InputError if the tasks file has none).
SimulationInput parse_input_spec(const std::string& spec, const TaskConfig& config);

struct CountsByVerdict {
  std::array<std::uint64_t, kVerdictCount> verdicts{};
  std::array<std::uint64_t, kReasonCount> by_reason{};
  std::array<std::uint64_t, kFrameStatusCount> by_frame_status{};  // Reason::not_edgep4, by status
  void add(const Decision& d);
  std::uint64_t operator[](Verdict v) const { return verdicts[static_cast<std::size_t>(v)]; }
  std::map<std::string, std::uint64_t> reasons() const;  // non-zero counts by reason name
};

struct BindingStats {
  explicit BindingStats(const FixedPointScales& s) : input_path(s), forwarded_path(s) {}
  std::uint64_t frames = 0;
  CountsByVerdict counts;
  std::uint64_t egress_frames = 0;
  std::uint64_t egress_bytes = 0;       // as captured (no FCS)
  std::uint64_t first_ns = 0, last_ns = 0;  // ingress times of the first and last frame
  PathLength input_path;       // positions of every frame that arrived
  PathLength forwarded_path;   // positions of the originals that left (not clones)

  double duration_s() const;   // frames x mean interval (the span plus one interval)
  std::uint64_t egress_wire_bytes() const { return egress_bytes + egress_frames * wire::kEthernetFcsBytes; }
  double data_rate_kbps() const;  // egress_wire_bytes * 8 / duration
  double traffic_reduction_percent() const;  // dropped / frames
};

struct PortStats {
  std::uint64_t frames = 0;
  std::uint64_t bytes = 0;
};

struct SimulationStats {
  explicit SimulationStats(const TaskConfig& c);
  std::uint64_t frames = 0;
  CountsByVerdict counts;
  std::vector<BindingStats> bindings;  // parallel to TaskConfig::bindings
  BindingStats unbound;                // coordinate_metadata frames with an unknown TID
  std::uint64_t not_edgep4 = 0;        // frames that were not coordinate_metadata
  std::map<std::uint16_t, PortStats> ports;
  std::vector<std::uint64_t> input_frames;  // per input

  void add(const Decision& d, const IngressFrame& in, const FixedPointScales& scales);
};

// Receives every decision in frame order (frame numbers start at 1).
class DecisionSink {
 public:
  virtual ~DecisionSink() = default;
  virtual void on_decision(std::uint64_t frame, const IngressFrame& in, const Decision& d) = 0;
};

struct InputSource {
  FrameSource* source = nullptr;
  std::uint16_t port = 0;
};

// Called now and then with frames processed so far.
using ProgressCallback = std::function<void(std::uint64_t frames)>;

// Merges the inputs by capture timestamp (ties: the earlier input first) and runs the
// model. Throws InputError when a capture is damaged (nothing is committed by callers).
SimulationStats run_simulation(const TaskConfig& config, std::span<const InputSource> inputs, DecisionSink* sink,
                               const ProgressCallback& progress = {});

// The whole job: DIR/port-<n>.pcap for every egress port of the configuration,
// DIR/decisions.csv and DIR/summary.json, all or nothing (OutputDirectory: DIR must be new,
// empty or an earlier simulate output). Progress on
// `progress` (if not null) for runs longer than a second.
SimulationStats simulate_to_directory(const TaskConfig& config, const std::vector<SimulationInput>& inputs,
                                      const std::filesystem::path& out_dir, std::ostream* progress);

nlohmann::json simulation_summary_json(const TaskConfig& config, const std::vector<SimulationInput>& inputs,
                                       const SimulationStats& stats);
// The human report simulate prints on stdout (counts per verdict, one row per binding).
std::string simulation_report(const TaskConfig& config, const SimulationStats& stats);

// Packets per second of the bare model over the inputs held in memory (no output).
struct BenchResult {
  std::uint64_t frames = 0;
  std::uint64_t passes = 0;
  double seconds = 0;
  double frames_per_second() const { return seconds > 0 ? static_cast<double>(frames) / seconds : 0; }
};
BenchResult benchmark_model(const TaskConfig& config, const std::vector<SimulationInput>& inputs,
                            double min_seconds);

}  // namespace edgep4
