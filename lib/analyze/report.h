#pragma once
// The one data model of `edgep4 analyze`: the analyzer fills it, and the text, JSON and
// HTML writers only print it (the per-frame CSV comes from FrameRecord, analyzer.h).
// Times are nanoseconds unless a name says otherwise.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "frame.h"
#include "latency_histogram.h"
#include "traffic_class.h"

namespace edgep4 {

struct CaptureReport {
  std::string file;
  std::string role;   // "capture", or "before" for the capture given with --before
  std::string clock;  // TelemetryClock::describe()
  std::uint64_t frames = 0;
  std::uint64_t captured_bytes = 0;  // frame bytes as captured (no pcap headers)
  std::uint64_t decoded = 0;
  std::uint64_t with_telemetry = 0;
  std::uint64_t first_ns = 0, last_ns = 0;  // capture timestamps of the first and last frame
  std::array<std::uint64_t, kFrameStatusCount> undecodable{};  // by FrameStatus (index 0, ok, stays 0)
  std::array<std::uint64_t, kTrafficClassCount> by_class{};
  std::uint64_t unknown_telemetry_version = 0;  // classified by port, no residence taken
  std::uint64_t implausible_residence = 0;      // over max_residence or an invalid timestamp
  std::uint64_t streams_not_tracked = 0;        // frames of streams beyond the tracking limit
};

struct ResidenceGroup {
  TrafficClass traffic_class = TrafficClass::unclassified;  // by-class groups
  std::uint16_t ingress_port = 0, egress_port = 0;          // by-port-pair groups
  DistributionSummary residence_ns;
};

struct LoopReport {
  std::uint64_t feedback = 0;     // frames the robot host sent (candidates for a correction)
  std::uint64_t corrections = 0;  // pose-correction clones received
  std::uint64_t matched = 0;
  std::uint64_t corrections_without_feedback = 0;
  DistributionSummary delay_ns;   // correction capture time - feedback capture time, same SID
};

struct StreamReport {
  std::size_t capture = 0;  // index into AnalysisReport::captures
  TrafficClass traffic_class = TrafficClass::unclassified;
  std::uint32_t src_ip = 0, dst_ip = 0;
  std::uint16_t src_port = 0, dst_port = 0;
  std::uint64_t frames = 0, expected = 0, missing = 0, duplicates = 0, reordered = 0;
  std::uint16_t first_sid = 0, last_sid = 0;
  double loss_pct = 0;
  DistributionSummary interarrival_ns;  // plain inter-packet delta, arrival order
  double jitter_rfc3550_ns = 0;
  // Set when the stream's SIDs do not advance at the nominal period: its own period, which
  // its jitter then takes for the sender clock (sequence_tracker.h).
  std::optional<double> sender_period_ns;
};

struct TrajectoryPoint {
  double x_mm = 0, y_mm = 0;
};

// The operator-command stream of one capture, as the paper's Tables 2 and 3 report it.
struct TremorReport {
  std::size_t capture = 0;
  std::uint64_t seen = 0;                // operator commands in the capture
  std::uint64_t discarded_sid_gaps = 0;  // SIDs missing between the first and last seen
  std::uint64_t sender_sids = 0;         // SIDs from the first to the last seen
  bool has_before = false;               // an exact before/after count is available
  std::size_t before_capture = 0;
  std::uint64_t before_seen = 0;
  std::uint64_t discarded_exact = 0;     // before frames whose SID never arrived
  std::uint64_t after_not_in_before = 0;
  std::uint64_t discarded = 0;           // exact when has_before, else the SID-gap count
  double duration_s = 0;                 // sender time: SIDs sent x nominal period
  double frame_bytes = 0;                // mean frame size on the wire: captured length + 4-byte FCS
  double rate_kbps = 0;                  // on-wire bytes x 8 / duration
  double before_rate_kbps = 0;
  double reduction_pct = 0;              // discarded / (seen + discarded)
  double drawing_length_mm = 0;
  double before_drawing_length_mm = 0;
  std::vector<TrajectoryPoint> trajectory;  // x-y path, decimated to at most kTrajectoryPoints
  std::vector<TrajectoryPoint> before_trajectory;
};
inline constexpr std::size_t kTrajectoryPoints = 2048;

struct AnalysisReport {
  std::string version;
  std::string config_source;
  std::vector<std::uint16_t> udp_ports;
  unsigned fsr_cells = 0;
  std::string fsr_cells_from;  // "config", "frames" (their payload length) or "default"
  std::uint64_t nominal_period_ns = 0;
  double relative_error_bound = 0;  // of inexact percentiles
  std::vector<CaptureReport> captures;
  std::uint64_t decoded_frames = 0;  // over all captures
  std::vector<ResidenceGroup> residence_by_class;  // classes with at least one residence
  std::vector<ResidenceGroup> residence_by_port_pair;
  std::uint64_t port_pairs_not_tracked = 0;  // residences of pairs beyond the tracking limit
  LoopReport loop;
  std::vector<StreamReport> streams;
  std::vector<TremorReport> tremor;
};

std::string format_ipv4(std::uint32_t ip);

}  // namespace edgep4
