#include "analyzer.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <optional>

#include "decimated_path.h"
#include "loop_matcher.h"
#include "sequence_tracker.h"
#include "sid_unwrap.h"
#include "trajectory.h"

namespace edgep4 {

// Named, not anonymous: Analyzer::Capture (declared in the header) holds Streams.
namespace analyzer_detail {

constexpr std::size_t kMaxStreamsPerCapture = 64;  // a testbed has a handful; bounds memory
constexpr std::size_t kMaxPortPairs = 64;
constexpr std::uint64_t kProgressEvery = 65536;

struct StreamKey {
  TrafficClass traffic_class;
  std::uint32_t src_ip, dst_ip;
  std::uint16_t src_port, dst_port;
  bool operator==(const StreamKey&) const = default;
};

struct Stream {
  StreamKey key;
  SequenceTracker sequence;
  Stream(StreamKey k, std::uint64_t period) : key(k), sequence(period) {}
};

}  // namespace analyzer_detail
using namespace analyzer_detail;

struct Analyzer::Shared {
  std::array<LogLinearHistogram, kTrafficClassCount> residence_by_class;
  struct PortPair {
    std::uint16_t ingress, egress;
    LogLinearHistogram residence;
  };
  std::vector<PortPair> port_pairs;
  std::size_t last_pair = 0;
  std::uint64_t port_pairs_not_tracked = 0;
  LoopMatcher loop;  // over all captures, so sent and received files match as one capture
  explicit Shared(std::uint64_t nominal_period_ns) : loop(nominal_period_ns) {}

  void record_residence(TrafficClass c, std::uint16_t in, std::uint16_t out, std::uint64_t ns) {
    residence_by_class[static_cast<std::size_t>(c)].record(ns);
    if (last_pair < port_pairs.size() && port_pairs[last_pair].ingress == in && port_pairs[last_pair].egress == out) {
      port_pairs[last_pair].residence.record(ns);
      return;
    }
    for (std::size_t i = 0; i < port_pairs.size(); ++i) {
      if (port_pairs[i].ingress == in && port_pairs[i].egress == out) {
        last_pair = i;
        port_pairs[i].residence.record(ns);
        return;
      }
    }
    if (port_pairs.size() == kMaxPortPairs) {
      ++port_pairs_not_tracked;
      return;
    }
    port_pairs.push_back({in, out, {}});
    last_pair = port_pairs.size() - 1;
    port_pairs.back().residence.record(ns);
  }
};

struct Analyzer::Capture {
  CaptureReport report;
  std::optional<TelemetryClock> configured_clock;  // wins over what the frames state
  TelemetryClock unstated_clock;                   // frames that state no clock
  std::array<TelemetryClock, wire::kTelemetryClockKinds> stated_clocks;
  std::array<std::uint64_t, wire::kTelemetryClockKinds> frames_by_clock{};

  const TelemetryClock& clock_of(std::uint16_t flags) {
    if (configured_clock) return *configured_clock;
    const auto kind = wire::telemetry_clock_of(flags);
    ++frames_by_clock[static_cast<std::size_t>(kind)];
    return kind == wire::TelemetryClockKind::unstated ? unstated_clock : stated_clocks[static_cast<std::size_t>(kind)];
  }
  // "agilio_mac (…), stated by the frames"; several clocks are listed with their counts.
  std::string describe_clock() const {
    if (configured_clock) return configured_clock->describe();
    std::vector<std::pair<std::uint64_t, std::string>> seen;
    for (std::size_t k = 0; k < frames_by_clock.size(); ++k) {
      if (!frames_by_clock[k]) continue;
      seen.emplace_back(frames_by_clock[k], k == static_cast<std::size_t>(wire::TelemetryClockKind::unstated)
                                                ? unstated_clock.describe() + ", not stated by the frames"
                                                : stated_clocks[k].describe() + ", stated by the frames");
    }
    if (seen.empty()) return "none (no telemetry)";
    if (seen.size() == 1) return seen.front().second;
    std::string out;
    for (const auto& [frames, what] : seen) out += fmt::format("{}{} frames: {}", out.empty() ? "" : "; ", frames, what);
    return out;
  }
  FrameSource* source = nullptr;
  std::uint64_t file_size = 0;
  std::vector<std::unique_ptr<Stream>> streams;
  std::size_t last_stream = 0;
  DecodedFrame decoded;
  bool before_role = false;  // the --before capture: its unclassified frames are operator commands
  // Operator commands (tremor report).
  std::uint64_t operator_frames = 0, operator_bytes = 0;
  std::optional<PathLength> path_length;  // lib/model/trajectory.h: the one drawing-length definition
  DecimatedPath path;
  std::optional<TremorReport> pair;  // filled by add_capture_pair

  Stream* stream_for(const StreamKey& key, std::uint64_t period) {
    if (last_stream < streams.size() && streams[last_stream]->key == key) return streams[last_stream].get();
    for (std::size_t i = 0; i < streams.size(); ++i) {
      if (streams[i]->key == key) {
        last_stream = i;
        return streams[i].get();
      }
    }
    if (streams.size() == kMaxStreamsPerCapture) return nullptr;
    streams.push_back(std::make_unique<Stream>(key, period));
    last_stream = streams.size() - 1;
    return streams.back().get();
  }
};

Analyzer::Analyzer(AnalyzeConfig config)
    : config_(std::move(config)), shared_(std::make_unique<Shared>(config_.nominal_period_ns)) {}
Analyzer::~Analyzer() = default;

namespace {

// Decodes one frame and feeds every accumulator; returns the class of a decoded frame.
struct FrameResult {
  bool decoded = false;
  TrafficClass traffic_class = TrafficClass::unclassified;
  std::uint16_t sid = 0;
  SidArrival arrival = SidArrival::in_order;  // in its stream (in_order for untracked streams)
};

}  // namespace

Analyzer::Capture& Analyzer::start(FrameSource& source, const std::filesystem::path& clock_key, const char* role) {
  auto c = std::make_unique<Capture>();
  c->report.file = source.name();
  c->report.role = role;
  c->configured_clock = config_.configured_clock_for(clock_key);
  c->unstated_clock = config_.clock;
  c->stated_clocks[static_cast<std::size_t>(wire::TelemetryClockKind::ns)] = TelemetryClock::defaults_for(ClockFormat::ns);
  c->stated_clocks[static_cast<std::size_t>(wire::TelemetryClockKind::bmv2_us)] =
      TelemetryClock::defaults_for(ClockFormat::bmv2_us);
  c->stated_clocks[static_cast<std::size_t>(wire::TelemetryClockKind::agilio_mac)] =
      TelemetryClock::defaults_for(ClockFormat::agilio_mac);
  c->stated_clocks[static_cast<std::size_t>(wire::TelemetryClockKind::linux_mono)] =
      TelemetryClock::defaults_for(ClockFormat::linux_mono);
  c->source = &source;
  c->path_length.emplace(config_.scales);
  c->file_size = source.size_bytes();
  captures_.push_back(std::move(c));
  return *captures_.back();
}

namespace {

void report_progress(const Analyzer::Capture& c, const std::function<void(const Progress&)>& progress, bool done) {
  if (!progress) return;
  Progress p;
  p.capture = &c.report.file;
  p.frames = c.report.frames;
  p.bytes = c.report.captured_bytes;
  p.file_size = c.file_size;
  p.done = done;
  progress(p);
}

FrameResult process_frame(Analyzer::Capture& c, std::size_t capture_index, const CapturedFrame& f,
                          const AnalyzeConfig& config, Analyzer::Shared& shared,
                          const std::function<void(const FrameRecord&)>& sink,
                          const std::function<void(const Progress&)>& progress) {
  FrameResult result;
  CaptureReport& r = c.report;
  if (r.frames == 0) r.first_ns = f.timestamp_ns;
  r.last_ns = f.timestamp_ns;
  ++r.frames;
  r.captured_bytes += f.bytes.size();
  if (r.frames % kProgressEvery == 0) report_progress(c, progress, false);

  const FrameStatus status = decode_edgep4_frame(f.bytes, config.decode, c.decoded);
  if (status != FrameStatus::ok) {
    ++r.undecodable[static_cast<std::size_t>(status)];
    return result;
  }
  const DecodedFrame& d = c.decoded;
  ++r.decoded;
  result.decoded = true;
  result.sid = d.coordinates.sid;
  result.traffic_class = classify_frame(d, config.classes);
  // The capture taken before suppression is the operator's stream by definition.
  if (c.before_role && result.traffic_class == TrafficClass::unclassified)
    result.traffic_class = TrafficClass::operator_command;
  ++r.by_class[static_cast<std::size_t>(result.traffic_class)];

  FrameRecord record;
  record.capture = capture_index;
  record.capture_name = &r.file;
  record.units_per_mm = config.scales.position_units_per_mm;
  record.frame_number = r.frames;
  record.capture_ns = f.timestamp_ns;
  record.frame_bytes = f.original_length;
  record.traffic_class = result.traffic_class;
  record.frame = &d;

  if (d.has_telemetry) {
    ++r.with_telemetry;
    if (!telemetry_version_known(d.telemetry)) {
      ++r.unknown_telemetry_version;
    } else {
      auto ns = c.clock_of(d.telemetry.flags).residence_ns(d.telemetry.ingress_ts, d.telemetry.egress_ts);
      if (!ns || *ns > config.max_residence_ns) {
        ++r.implausible_residence;
      } else {
        record.has_residence = true;
        record.residence_ns = *ns;
        shared.record_residence(result.traffic_class, d.telemetry.ingress_port, d.telemetry.egress_port, *ns);
      }
    }
  }

  const StreamKey key{result.traffic_class, d.udp.src_ip, d.udp.dst_ip, d.udp.src_port, d.udp.dst_port};
  if (Stream* s = c.stream_for(key, config.nominal_period_ns))
    result.arrival = s->sequence.observe(d.coordinates.sid, f.timestamp_ns);
  else ++r.streams_not_tracked;

  // Pose-correction loop as seen at the robot host: everything the switch forwards carries
  // telemetry, so a feedback frame without it is one the robot host sent.
  const bool feedback = !d.has_telemetry && (result.traffic_class == TrafficClass::robot_feedback ||
                                             result.traffic_class == TrafficClass::unclassified);
  if (feedback) shared.loop.feedback(result.sid, f.timestamp_ns);
  else if (result.traffic_class == TrafficClass::pose_correction_clone) shared.loop.correction(result.sid, f.timestamp_ns);

  if (result.traffic_class == TrafficClass::operator_command) {
    ++c.operator_frames;
    c.operator_bytes += f.original_length + wire::kEthernetFcsBytes;  // on the wire, as simulate and the paper count
    const double units = config.scales.position_units_per_mm;
    const double x = from_fixed16(d.coordinates.x, units), y = from_fixed16(d.coordinates.y, units);
    c.path_length->add({d.coordinates.x, d.coordinates.y, d.coordinates.z});
    c.path.add({x, y});
  }

  if (sink) sink(record);
  return result;
}

}  // namespace

void Analyzer::add_capture(FrameSource& source, const std::filesystem::path& clock_key) {
  Capture& c = start(source, clock_key, "capture");
  const std::size_t index = captures_.size() - 1;
  CapturedFrame f;
  while (source.next(f)) process_frame(c, index, f, config_, *shared_, frame_sink_, progress_sink_);
  report_progress(c, progress_sink_, true);
}

namespace {

bool is_command(const FrameResult& r) { return r.decoded && r.traffic_class == TrafficClass::operator_command; }
bool is_new_command(const FrameResult& r) { return is_command(r) && r.arrival != SidArrival::duplicate; }

}  // namespace

void Analyzer::add_capture_pair(FrameSource& before, const std::filesystem::path& before_key, FrameSource& after,
                                const std::filesystem::path& after_key) {
  Capture& b = start(before, before_key, "before");
  b.before_role = true;
  const std::size_t b_index = captures_.size() - 1;
  Capture& a = start(after, after_key, "capture");
  const std::size_t a_index = captures_.size() - 1;

  // The after stream is a subsequence of the before stream (suppression only drops). Both
  // are unwrapped to 64-bit SIDs, so a pairing is exact for any capture length and an after
  // command that is not in the before capture is counted as such, also when its 16-bit SID
  // looks like one a wrap away. The first after command is found by its 16-bit SID among the
  // next wrap of before commands (the after capture may start later); each later one is
  // unwrapped against the last match (advanced by the time since, over a gap of more than
  // half a wrap). The before commands not yet matched wait in order, and are read only as far
  // as the after SID could still come, plus a margin for a before capture that reordered
  // some; those passed over are remembered (one wrap of them), so a command that arrives
  // late in the after capture is taken back from the discards. Only commands count: a
  // duplicate (one command captured twice) is skipped on either side.
  constexpr std::uint64_t kReorderMargin = 64;
  std::deque<std::uint64_t> waiting;  // extended SIDs of unmatched before commands, in order
  WaitingBySid waiting_set, passed;   // the same as a set; the discarded ones
  std::optional<std::uint64_t> before_highest, last_match;
  std::uint64_t last_match_ns = 0;
  bool before_done = false;
  std::uint64_t discarded = 0, not_in_before = 0;
  auto pass_over = [&]() {
    const std::uint64_t sid = waiting.front();
    waiting.pop_front();
    waiting_set.erase(sid);
    waiting_set.forget_below(one_wrap_below(sid));  // keeps the sets about two wraps wide
    passed.put(sid, 0);
    passed.forget_below(one_wrap_below(sid));
    ++discarded;
  };
  auto pull = [&]() {
    CapturedFrame f;
    while (before.next(f)) {
      FrameResult r = process_frame(b, b_index, f, config_, *shared_, frame_sink_, progress_sink_);
      if (!is_new_command(r)) continue;
      const std::uint64_t extended = extend_sid(before_highest.value_or(kExtendedSidOrigin), r.sid);
      if (!before_highest || extended > *before_highest) before_highest = extended;
      if (waiting.size() == kSidSpace) pass_over();  // a wrap behind the after stream: discarded
      waiting.push_back(extended);
      waiting_set.put(extended, 0);
      return true;
    }
    before_done = true;
    return false;
  };
  // The extended SID of the first after command: the first waiting or coming before command
  // with its 16-bit SID, within a wrap.
  auto first_match = [&](std::uint16_t sid) -> std::optional<std::uint64_t> {
    for (std::size_t i = 0;; ++i) {
      if (i == waiting.size() && (i == kSidSpace || !pull())) return std::nullopt;
      if (static_cast<std::uint16_t>(waiting[i]) == sid) return waiting[i];
    }
  };

  CapturedFrame f;
  while (after.next(f)) {
    FrameResult r = process_frame(a, a_index, f, config_, *shared_, frame_sink_, progress_sink_);
    if (!is_new_command(r)) continue;
    std::optional<std::uint64_t> sid;
    if (!last_match) {
      sid = first_match(r.sid);
    } else {
      const std::uint64_t elapsed = f.timestamp_ns > last_match_ns ? f.timestamp_ns - last_match_ns : 0;
      sid = extend_sid(reference_after(*last_match, elapsed, config_.nominal_period_ns), r.sid);
      while (!waiting_set.at(*sid) && !before_done && before_highest < *sid + kReorderMargin) pull();
    }
    if (sid && waiting_set.at(*sid)) {
      while (waiting.front() != *sid) pass_over();
      waiting.pop_front();
      waiting_set.erase(*sid);
      waiting_set.forget_below(one_wrap_below(*sid));
      last_match = sid;
      last_match_ns = f.timestamp_ns;
    } else if (sid && passed.at(*sid)) {
      passed.erase(*sid);  // late: it was passed, not discarded
      --discarded;
    } else {
      ++not_in_before;
    }
  }
  while (!waiting.empty()) pass_over();
  while (!before_done) {
    if (pull()) pass_over();
  }
  report_progress(b, progress_sink_, true);
  report_progress(a, progress_sink_, true);

  TremorReport t;
  t.has_before = true;
  t.before_capture = b_index;
  t.discarded_exact = discarded;
  t.after_not_in_before = not_in_before;
  a.pair = t;
}

AnalysisReport Analyzer::finish() {
  AnalysisReport rep;
  rep.version = EDGEP4_VERSION;
  rep.config_source = config_.source;
  rep.udp_ports = config_.decode.udp_ports;
  rep.fsr_cells = config_.decode.fsr_cells;
  rep.fsr_cells_from = config_.fsr_cells_from;
  rep.nominal_period_ns = config_.nominal_period_ns;
  rep.relative_error_bound = LogLinearHistogram::kRelativeErrorBound;

  for (const auto& c : captures_) {
    rep.captures.push_back(c->report);
    rep.captures.back().clock = c->describe_clock();
    rep.decoded_frames += c->report.decoded;
  }
  for (TrafficClass cls : kTrafficClasses) {
    const auto& h = shared_->residence_by_class[static_cast<std::size_t>(cls)];
    if (h.count() == 0) continue;
    ResidenceGroup g;
    g.traffic_class = cls;
    g.residence_ns = summarize(h);
    rep.residence_by_class.push_back(std::move(g));
  }
  auto pairs = shared_->port_pairs;
  std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) {
    return std::pair(x.ingress, x.egress) < std::pair(y.ingress, y.egress);
  });
  for (const auto& p : pairs) {
    ResidenceGroup g;
    g.ingress_port = p.ingress;
    g.egress_port = p.egress;
    g.residence_ns = summarize(p.residence);
    rep.residence_by_port_pair.push_back(std::move(g));
  }
  rep.port_pairs_not_tracked = shared_->port_pairs_not_tracked;
  rep.loop = shared_->loop.report();

  const double period_s = static_cast<double>(config_.nominal_period_ns) * 1e-9;
  struct OperatorTotals {
    std::uint64_t expected = 0, missing = 0;
  };
  std::vector<OperatorTotals> totals(captures_.size());
  for (std::size_t i = 0; i < captures_.size(); ++i) {
    for (const auto& s : captures_[i]->streams) {
      const SequenceTracker& q = s->sequence;
      StreamReport sr;
      sr.capture = i;
      sr.traffic_class = s->key.traffic_class;
      sr.src_ip = s->key.src_ip;
      sr.dst_ip = s->key.dst_ip;
      sr.src_port = s->key.src_port;
      sr.dst_port = s->key.dst_port;
      sr.frames = q.frames();
      sr.expected = q.expected();
      sr.missing = q.missing();
      sr.duplicates = q.duplicates();
      sr.reordered = q.reordered();
      sr.first_sid = q.first_sid();
      sr.last_sid = q.highest_sid();
      sr.loss_pct = sr.expected == 0 ? 0.0 : 100.0 * static_cast<double>(sr.missing) / static_cast<double>(sr.expected);
      sr.interarrival_ns = summarize(q.interarrival_ns());
      sr.jitter_rfc3550_ns = q.jitter_ns();
      if (!q.period_fits()) sr.sender_period_ns = q.measured_period_ns();
      rep.streams.push_back(std::move(sr));
      if (s->key.traffic_class == TrafficClass::operator_command) {
        totals[i].expected += q.expected();
        totals[i].missing += q.missing();
      }
    }
  }
  for (std::size_t i = 0; i < captures_.size(); ++i) {
    const Capture& c = *captures_[i];
    if (c.report.role == "before" || (c.operator_frames == 0 && !c.pair)) continue;
    TremorReport t = c.pair.value_or(TremorReport{});
    t.capture = i;
    t.seen = c.operator_frames;
    t.discarded_sid_gaps = totals[i].missing;
    t.sender_sids = totals[i].expected;
    t.drawing_length_mm = c.path_length->length_mm();
    t.trajectory = c.path.points();
    t.frame_bytes = c.operator_frames == 0 ? 0.0
                                           : static_cast<double>(c.operator_bytes) / static_cast<double>(c.operator_frames);
    std::uint64_t sender_sids = t.sender_sids;
    if (t.has_before) {
      const Capture& b = *captures_[t.before_capture];
      t.before_seen = b.operator_frames;
      t.before_drawing_length_mm = b.path_length->length_mm();
      t.before_trajectory = b.path.points();
      t.discarded = t.discarded_exact;
      sender_sids = totals[t.before_capture].expected;
    } else {
      t.discarded = t.discarded_sid_gaps;
    }
    t.duration_s = static_cast<double>(sender_sids) * period_s;
    if (t.duration_s > 0) {
      t.rate_kbps = static_cast<double>(c.operator_bytes) * 8.0 / t.duration_s / 1000.0;
      if (t.has_before)
        t.before_rate_kbps = static_cast<double>(captures_[t.before_capture]->operator_bytes) * 8.0 / t.duration_s / 1000.0;
    }
    const double total = static_cast<double>(t.seen + t.discarded);
    t.reduction_pct = total == 0 ? 0.0 : 100.0 * static_cast<double>(t.discarded) / total;
    rep.tremor.push_back(std::move(t));
  }
  return rep;
}

std::string format_ipv4(std::uint32_t ip) {
  return fmt::format("{}.{}.{}.{}", ip >> 24, (ip >> 16) & 0xFF, (ip >> 8) & 0xFF, ip & 0xFF);
}

}  // namespace edgep4
