#include "twin_run.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <queue>
#include <tuple>

#include "error.h"
#include "frame.h"
#include "link_model.h"
#include "model_rules.h"
#include "output_directory.h"
#include "output_file.h"
#include "pcap_io.h"
#include "switch_model.h"

namespace edgep4 {

std::string_view twin_variant_name(TwinVariant v) {
  switch (v) {
    case TwinVariant::edge: return "edge";
    case TwinVariant::no_suppression: return "no_suppression";
    case TwinVariant::operator_baseline: return "operator_baseline";
  }
  return "?";
}

const TwinRun* TwinResult::find(TwinVariant v) const {
  for (const TwinRun& r : runs)
    if (r.variant == v) return &r;
  return nullptr;
}

namespace {

using Bytes = std::vector<std::uint8_t>;

// Where a frame is: the four nodes of the chain. Links join neighbours.
enum class Node { operator_host, edge1, edge2, robot_host };
enum class LinkId { operator_link = 0, network = 1, robot = 2 };

constexpr std::uint64_t kNoFeedback = ~std::uint64_t{0};

struct Event {
  enum class Kind { command_due, feedback_due, grip_change, regrip_done, operator_correction_due, transmit, arrive };
  std::uint64_t t = 0;
  std::uint64_t seq = 0;  // ties keep the order they were scheduled in: deterministic
  Kind kind = Kind::command_due;
  LinkId link = LinkId::operator_link;
  int direction = kTowardRobot;
  std::uint64_t generation = 0;  // regrip_done: the grip it belongs to
  std::size_t index = 0;         // grip_change: the event
  std::uint64_t feedback = kNoFeedback;  // the robot feedback this frame is, or answers (a clone, a correction)
  std::shared_ptr<const Bytes> frame;
  bool operator>(const Event& o) const { return t != o.t ? t > o.t : seq > o.seq; }
  Event&& with_link(LinkId l) && { link = l; return std::move(*this); }
  Event&& with_direction(int d) && { direction = d; return std::move(*this); }
  Event&& with_generation(std::uint64_t g) && { generation = g; return std::move(*this); }
  Event&& with_index(std::size_t i) && { index = i; return std::move(*this); }
  Event&& with_frame(std::shared_ptr<const Bytes> f) && { frame = std::move(f); return std::move(*this); }
  Event&& with_feedback(std::uint64_t f) && { feedback = f; return std::move(*this); }
};

Event ev(std::uint64_t t, Event::Kind kind) {
  Event e;
  e.t = t;
  e.kind = kind;
  return e;
}

// The run's clock starts at the synth epoch, so captures carry a plausible date and line up
// with synth's; reports give times since the start.
constexpr std::uint64_t kStart = kSynthEpochNs;

std::uint64_t ns_of_seconds(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e9)); }

TaskConfig with_kind_forward(TaskConfig c, wire::TaskKind kind) {
  for (TaskBinding& b : c.bindings)
    if (b.kind == kind) b.kind = wire::TaskKind::forward;
  return c;
}

GripTraceOptions contact_for(const GripTraceOptions& base, const GripPose& g) {
  GripTraceOptions o = base;
  o.grip_case = g.state == GripState::tilted ? GripCase::tilted
                : g.state == GripState::empty ? GripCase::empty
                                              : GripCase::correct;
  o.angle_deg = g.tilt_deg;
  o.offset_mm = g.offset_mm;
  return o;
}

class Twin {
 public:
  Twin(const Topology& t, TwinVariant variant, OutputDirectory* out)
      : t_(t),
        edge1_config_(variant == TwinVariant::no_suppression
                          ? with_kind_forward(t.edge1, wire::TaskKind::tremor_suppression)
                          : t.edge1),
        edge2_config_(variant == TwinVariant::operator_baseline
                          ? with_kind_forward(t.edge2, wire::TaskKind::pose_correction)
                          : t.edge2),
        edge1_(edge1_config_),
        edge2_(edge2_config_),
        pose_(t.edge2.bindings[t.pose_binding].pose),
        robot_rng_(link_seed(t.seed, "robot-host", 0)),
        gain_rng_(link_seed(t.seed, "fsr-gains", 0)),
        decode_{{t.edge2.udp_port}, t.edge2.fsr_cells},
        end_(kStart + ns_of_seconds(t.seconds)) {
    run_.variant = variant;
    const std::array<const LinkSpec*, 3> specs{&t.operator_link, &t.network_link, &t.robot_link};
    for (std::size_t i = 0; i < 3; ++i) {
      run_.links[i].name = specs[i]->name;
      for (int d = 0; d < 2; ++d) links_[i][d].emplace(*specs[i], link_seed(t.seed, specs[i]->name, d));
    }
    gains_ = fsr_gains(t.robot_host.contact.geometry.cells(), gain_rng_);
    const Geometry& g = t.robot_host.contact.geometry;
    const Quaternion& q = g.reference_orientation;
    quaternion_ = {quaternion_to_fixed(q.x, g.scales, "qx", "twin robot"), quaternion_to_fixed(q.y, g.scales, "qy", "twin robot"),
                   quaternion_to_fixed(q.z, g.scales, "qz", "twin robot"), quaternion_to_fixed(q.w, g.scales, "qw", "twin robot")};
    const std::size_t bins = static_cast<std::size_t>((end_ - kStart + kTimelineBinNs - 1) / kTimelineBinNs);
    run_.network_commands_per_bin.assign(bins, 0);
    run_.corrections_per_bin.assign(bins, 0);
    feedback_.resize(kFeedbackWindow);
    if (out) open_captures(*out);
  }

  TwinRun run() {
    start_operator();
    schedule(ev(feedback_time(0), Event::Kind::feedback_due));
    set_grip(kStart, t_.robot_host.initial);
    for (std::size_t i = 0; i < t_.robot_host.events.size(); ++i) {
      run_.events.push_back(EventOutcome{t_.robot_host.events[i], {}, {}, {}});
      event_start_ns_.push_back(kStart + ns_of_seconds(t_.robot_host.events[i].at_s));
      schedule(ev(kStart + ns_of_seconds(t_.robot_host.events[i].at_s), Event::Kind::grip_change).with_index(i));
    }
    while (!queue_.empty()) {
      Event e = queue_.top();
      if (e.t >= end_) break;
      queue_.pop();
      handle(e);
    }
    while (!queue_.empty()) {
      if (queue_.top().kind == Event::Kind::transmit || queue_.top().kind == Event::Kind::arrive) ++run_.in_flight_at_end;
      queue_.pop();
    }
    run_.tilt_deg.emplace_back(t_.seconds, run_.tilt_deg.empty() ? 0.0 : run_.tilt_deg.back().second);
    for (auto& w : captures_)
      if (w) w->commit();
    return std::move(run_);
  }

 private:
  // ---- scheduling ---------------------------------------------------------------------
  void schedule(Event e) {
    e.seq = seq_++;
    queue_.push(std::move(e));
  }

  void handle(const Event& e) {
    switch (e.kind) {
      case Event::Kind::command_due: send_next_command(e.t); break;
      case Event::Kind::feedback_due: send_feedback(e.t); break;
      case Event::Kind::grip_change: {
        current_event_ = static_cast<int>(e.index);
        set_grip(e.t, t_.robot_host.events[e.index].grip);
        break;
      }
      case Event::Kind::regrip_done:
        if (e.generation == grip_generation_) straighten(e.t);
        break;
      case Event::Kind::operator_correction_due: send_from_host(Node::operator_host, e.t, e.frame, e.feedback); break;
      case Event::Kind::transmit: transmit(e); break;
      case Event::Kind::arrive: arrive(e); break;
    }
  }

  // ---- captures -----------------------------------------------------------------------
  enum Capture { kHostOperator, kHostRobot, kLinkOperator, kLinkNetwork, kLinkRobot, kCaptureCount };
  void open_captures(OutputDirectory& out) {
    static constexpr std::array<const char*, kCaptureCount> kNames{"host-operator", "host-robot", "link-operator",
                                                                   "link-network", "link-robot"};
    for (int i = 0; i < kCaptureCount; ++i)
      captures_[i] = std::make_unique<PcapWriter>(
          out.create(fmt::format("{}-{}.pcap", twin_variant_name(run_.variant), kNames[i])));
  }
  void capture(int which, std::uint64_t t, const Bytes& frame) {
    if (captures_[which]) captures_[which]->write(t, frame);
  }

  // ---- links --------------------------------------------------------------------------
  // The link a node's port leads to, and the direction a frame takes on it.
  struct Hop {
    LinkId link;
    int direction;
  };
  std::optional<Hop> hop_from(Node node, std::uint16_t port) const {
    switch (node) {
      case Node::operator_host: return Hop{LinkId::operator_link, kTowardRobot};
      case Node::robot_host: return Hop{LinkId::robot, kTowardOperator};
      case Node::edge1:
        if (port == edge1_config_.operator_port) return Hop{LinkId::operator_link, kTowardOperator};
        if (port == edge1_config_.robot_port) return Hop{LinkId::network, kTowardRobot};
        return std::nullopt;
      case Node::edge2:
        if (port == edge2_config_.operator_port) return Hop{LinkId::network, kTowardOperator};
        if (port == edge2_config_.robot_port) return Hop{LinkId::robot, kTowardRobot};
        return std::nullopt;
    }
    return std::nullopt;
  }

  void put_on_link(LinkId link, int direction, std::uint64_t t, std::shared_ptr<const Bytes> frame, std::uint64_t feedback) {
    schedule(ev(t, Event::Kind::transmit).with_link(link).with_direction(direction).with_frame(std::move(frame)).with_feedback(feedback));
  }

  void transmit(const Event& e) {
    const auto li = static_cast<std::size_t>(e.link);
    capture(kLinkOperator + static_cast<int>(li), e.t, *e.frame);
    LinkCounts& c = run_.links[li].directions[e.direction];
    ++c.frames;
    c.bytes += e.frame->size() + wire::kEthernetFcsBytes;
    DecodedFrame d;
    const bool command = decode_edgep4_frame(*e.frame, decode_, d) == FrameStatus::ok &&
                         wire::task_id_of(d.coordinates.tid) != t_.robot_host.tid && e.direction == kTowardRobot;
    if (command) {
      ++c.commands;
      c.command_bytes += e.frame->size() + wire::kEthernetFcsBytes;
      if (e.link == LinkId::network) {
        const auto bin = static_cast<std::size_t>((e.t - kStart) / kTimelineBinNs);
        if (bin < run_.network_commands_per_bin.size()) ++run_.network_commands_per_bin[bin];
      }
    }
    LinkDirection& link = *links_[li][e.direction];
    const std::uint64_t queue_drops = link.queue_drops();
    const std::optional<std::uint64_t> at = link.transmit(e.t, e.frame->size());
    if (!at) {
      ++c.lost;
      c.queue_drops += link.queue_drops() - queue_drops;
      return;
    }
    schedule(ev(*at, Event::Kind::arrive).with_link(e.link).with_direction(e.direction).with_frame(e.frame).with_feedback(e.feedback));
  }

  void arrive(const Event& e) {
    // Where the far end of the link is, and on which of its ports the frame comes in.
    switch (e.link) {
      case LinkId::operator_link:
        if (e.direction == kTowardRobot) through_switch(Node::edge1, edge1_, edge1_config_.operator_port, e);
        else operator_receives(e.t, *e.frame, e.feedback);
        break;
      case LinkId::network:
        if (e.direction == kTowardRobot) through_switch(Node::edge2, edge2_, edge2_config_.operator_port, e);
        else through_switch(Node::edge1, edge1_, edge1_config_.robot_port, e);
        break;
      case LinkId::robot:
        if (e.direction == kTowardRobot) robot_receives(e.t, *e.frame, e.feedback);
        else through_switch(Node::edge2, edge2_, edge2_config_.robot_port, e);
        break;
    }
  }

  void through_switch(Node node, SwitchModel& model, std::uint16_t port, const Event& e) {
    const IngressFrame in{*e.frame, static_cast<std::uint32_t>(e.frame->size()), e.t, port};
    const Decision& d = model.process(in);
    // A frame a switch drops is gone from the loop: counted by reason, except the drops that
    // are the tremor filter's job.
    if (d.egress_count == 0 && d.reason != Reason::below_threshold)
      ++run_.switch_drops[node == Node::edge1 ? 0 : 1][std::string(reason_name(d.reason, d.frame_status))];
    for (const EgressFrame& out : d.emitted()) {
      const std::optional<Hop> hop = hop_from(node, out.port);
      if (!hop) {
        ++run_.unconnected_port_frames;
        continue;
      }
      put_on_link(hop->link, hop->direction, out.timestamp_ns,
                  std::make_shared<const Bytes>(out.bytes.begin(), out.bytes.end()), e.feedback);
    }
  }

  void send_from_host(Node host, std::uint64_t t, std::shared_ptr<const Bytes> frame, std::uint64_t feedback) {
    capture(host == Node::operator_host ? kHostOperator : kHostRobot, t, *frame);
    const Hop hop = *hop_from(host, 0);
    put_on_link(hop.link, hop.direction, t, std::move(frame), feedback);
  }

  // ---- feedback bookkeeping -----------------------------------------------------------
  // What the robot knew when it sent feedback `index`: the twin follows each frame by its
  // 64-bit index (the 16-bit SID on the wire wraps), over a window of recent feedback.
  struct FeedbackRecord {
    std::uint64_t index = kNoFeedback;
    std::uint64_t sent_ns = 0;
    std::uint64_t generation = 0;  // of the grip it reported
    int event = -1;                // the event whose grip it reported
    bool bad = false;              // tilted or empty: a grip the operator is to hear about
    bool clone_matched = false, operator_matched = false;
  };
  static constexpr std::size_t kFeedbackWindow = std::size_t{1} << 20;
  FeedbackRecord* feedback_record(std::uint64_t index) {
    if (index == kNoFeedback) return nullptr;
    FeedbackRecord& r = feedback_[index & (kFeedbackWindow - 1)];
    return r.index == index ? &r : nullptr;
  }

  // ---- operator host ------------------------------------------------------------------
  void start_operator() {
    const OperatorHostSpec& o = t_.operator_host;
    if (o.trace) {
      OperatorTraceOptions options = *o.trace;
      options.start_ns = kStart;
      trace_.emplace(options);
    } else {
      capture_.emplace(o.capture);
    }
    schedule_next_command();
  }

  void schedule_next_command() {
    if (trace_) {
      SynthFrame f;
      if (!trace_->next(f)) return;
      next_command_ = std::make_shared<const Bytes>(build_edgep4_frame(operator_to_robot_addressing({}), f.m));
      schedule(ev(f.timestamp_ns, Event::Kind::command_due));
      return;
    }
    CapturedFrame f;
    while (capture_->next(f)) {
      if (f.bytes.size() < f.original_length) continue;  // cut by the snap length: cannot be sent again
      if (!capture_first_ns_) capture_first_ns_ = f.timestamp_ns;
      if (f.timestamp_ns < *capture_first_ns_) {
        throw InputError(fmt::format("{}: frame {} is earlier than the first frame: a command capture must be in time order",
                                     t_.operator_host.capture.string(), capture_->frames_read()));
      }
      next_command_ = std::make_shared<const Bytes>(f.bytes.begin(), f.bytes.end());
      schedule(ev(kStart + (f.timestamp_ns - *capture_first_ns_), Event::Kind::command_due));
      return;
    }
  }

  void send_next_command(std::uint64_t t) {
    ++run_.commands_sent;
    send_from_host(Node::operator_host, t, next_command_, kNoFeedback);
    schedule_next_command();
  }

  void operator_receives(std::uint64_t t, const Bytes& frame, std::uint64_t feedback) {
    capture(kHostOperator, t, frame);
    DecodedFrame d;
    if (decode_edgep4_frame(frame, decode_, d) != FrameStatus::ok) return;
    if (wire::task_id_of(d.coordinates.tid) != t_.robot_host.tid) return;
    ++run_.feedback_received;
    const CoordinateMetadata& m = d.coordinates;
    bool bad_grip = false;
    std::optional<CoordinateMetadata> correction;
    if (run_.variant == TwinVariant::operator_baseline) {
      // The conventional loop: the operator's host inspects the FSR fields with the same scan
      // and table the switch would use, and sends the corrected pose back over the network.
      const rules::FsrScan scan = rules::scan_fsr({m.fsr.data(), m.fsr_count},
                                                  static_cast<std::uint16_t>(pose_.table.geometry.columns),
                                                  {pose_.fsr_threshold, pose_.grip_ok_threshold});
      const PoseEntry* entry = rules::pose_lookup(pose_.table, scan);
      if (entry && entry->action == PoseAction::grip_ok && rules::trust_grip_ok(scan)) operator_armed_ = true;
      if (entry && (entry->action == PoseAction::correct || entry->action == PoseAction::no_tool)) bad_grip = true;
      if (entry && entry->action == PoseAction::correct) {
        // A crooked grip other than the one last corrected is a new slip: correct it at once.
        if (last_corrected_key_ != std::make_tuple(scan.se, scan.es, scan.all_active)) operator_armed_ = true;
        last_corrected_key_ = std::make_tuple(scan.se, scan.es, scan.all_active);
        correction = m;
        correction->tid = wire::with_grip_status(m.tid, wire::GripStatus::none);
        rules::pose_correct(*correction, entry->fixed);
      }
    } else {
      const wire::GripStatus s = wire::grip_status_of(m.tid);
      bad_grip = s == wire::GripStatus::corrected || s == wire::GripStatus::no_tool;
    }
    // Told about an event: the first report of a bad grip by feedback sent under that event.
    const FeedbackRecord* sent = feedback_record(feedback);
    if (bad_grip && sent && sent->bad && sent->event >= 0) {
      EventOutcome& ev = run_.events[static_cast<std::size_t>(sent->event)];
      if (!ev.operator_told_ns) ev.operator_told_ns = t - event_start_ns_[static_cast<std::size_t>(sent->event)];
    }
    if (!correction) return;
    const OperatorBaseline& b = *t_.operator_host.baseline;
    const bool retry_due = last_operator_correction_ns_ && t >= *last_operator_correction_ns_ + ns_of_seconds(b.retry_ms / 1e3);
    if (!operator_armed_ && !retry_due) return;
    operator_armed_ = false;
    const std::uint64_t send = t + ns_of_seconds(b.reaction_ms / 1e3);
    last_operator_correction_ns_ = send;
    ++run_.operator_corrections_sent;
    schedule(ev(send, Event::Kind::operator_correction_due)
                 .with_frame(std::make_shared<const Bytes>(build_edgep4_frame(operator_to_robot_addressing({}), *correction)))
                 .with_feedback(feedback));
  }

  // ---- robot host ---------------------------------------------------------------------
  std::uint64_t feedback_time(std::uint64_t index) {
    const double period = 1e9 / t_.robot_host.feedback_hz;
    const double jitter = std::clamp(robot_rng_.normal(0, t_.robot_host.jitter_us * 1e3), -0.4 * period, 0.4 * period);
    return kStart + static_cast<std::uint64_t>(std::llround(std::max(0.0, static_cast<double>(index) * period + jitter)));
  }

  void set_grip(std::uint64_t t, const GripPose& g) {
    grip_ = g;
    ++grip_generation_;  // a regrip under way belonged to the previous grip
    record_tilt(t);
  }

  void record_tilt(std::uint64_t t) {
    const double s = static_cast<double>(t - kStart) * 1e-9;
    const double tilt = grip_.state == GripState::tilted     ? grip_.tilt_deg
                        : grip_.state == GripState::straight ? 0.0
                                                             : std::numeric_limits<double>::quiet_NaN();
    if (!run_.tilt_deg.empty()) run_.tilt_deg.emplace_back(s, run_.tilt_deg.back().second);  // a step, not a ramp
    run_.tilt_deg.emplace_back(s, tilt);
  }

  void straighten(std::uint64_t t) {
    grip_ = GripPose{};
    record_tilt(t);
    if (current_event_ >= 0) {
      EventOutcome& ev = run_.events[static_cast<std::size_t>(current_event_)];
      if (!ev.straight_ns) ev.straight_ns = t - event_start_ns_[static_cast<std::size_t>(current_event_)];
    }
  }

  void send_feedback(std::uint64_t t) {
    const GripTraceOptions contact = contact_for(t_.robot_host.contact, grip_);
    CoordinateMetadata m = robot_feedback_header(static_cast<std::uint16_t>(feedback_index_), t_.robot_host.tid,
                                                 position_, quaternion_, contact.geometry.cells());
    const bool closed = grip_.state != GripState::open;
    // The sensor noise of frame i is drawn from its own seed, so every run reads the same noise
    // for the same frame under the same grip, whatever the grips before it drew.
    PortableRandom noise(link_seed(t_.seed ^ feedback_index_, "fsr-noise", 0));
    for (unsigned c = 0; c < m.fsr_count; ++c)
      m.fsr[c] = fsr_reading(contact, gains_[c], closed ? contact_coverage(contact, c) : 0.0, noise);
    FeedbackRecord& r = feedback_[feedback_index_ & (kFeedbackWindow - 1)];
    r = FeedbackRecord{feedback_index_, t, grip_generation_, current_event_,
                       grip_.state == GripState::tilted || grip_.state == GripState::empty, false, false};
    ++run_.feedback_sent;
    send_from_host(Node::robot_host, t, std::make_shared<const Bytes>(build_edgep4_frame(robot_to_operator_addressing({}), m)),
                   feedback_index_);
    schedule(ev(feedback_time(++feedback_index_), Event::Kind::feedback_due));
  }

  void robot_receives(std::uint64_t t, const Bytes& frame, std::uint64_t feedback) {
    capture(kHostRobot, t, frame);
    DecodedFrame d;
    if (decode_edgep4_frame(frame, decode_, d) != FrameStatus::ok) return;
    const CoordinateMetadata& m = d.coordinates;
    if (wire::task_id_of(m.tid) != t_.robot_host.tid) {
      // A command: the tool follows it, keeping the offset of the corrections applied so far.
      ++run_.commands_received;
      command_ = {m.x, m.y, m.z};
      for (int k = 0; k < 3; ++k) position_[k] = rules::saturating_add_int16(command_[k], offset_[k]);
      return;
    }
    ++run_.corrections_received;
    const std::size_t bin = static_cast<std::size_t>((t - kStart) / kTimelineBinNs);
    if (bin < run_.corrections_per_bin.size()) ++run_.corrections_per_bin[bin];
    const bool clone = d.has_telemetry && (d.telemetry.flags & wire::kFlagClone);
    FeedbackRecord* answered = feedback_record(feedback);
    if (answered && !(clone ? answered->clone_matched : answered->operator_matched)) {
      (clone ? run_.loop_ns : run_.operator_loop_ns).record(t - answered->sent_ns);
      (clone ? answered->clone_matched : answered->operator_matched) = true;
      if (clone) ++run_.loop_matched;
    } else if (clone) {
      ++run_.clones_without_feedback;
    }
    // Only a correction computed from the grip the tool still has, and not already being
    // applied, moves the tool: the ones for feedback sent before (or during) a regrip, or under
    // an earlier grip, describe a pose the tool is no longer in.
    if (!answered || answered->generation != grip_generation_ || grip_.state != GripState::tilted ||
        regripping_generation_ == grip_generation_)
      return;
    for (int k = 0; k < 3; ++k) offset_[k] = static_cast<std::int16_t>(std::clamp(
                                    (k == 0 ? m.x : k == 1 ? m.y : m.z) - command_[k], -32768, 32767));
    position_ = {m.x, m.y, m.z};
    quaternion_ = {m.qx, m.qy, m.qz, m.qw};
    ++run_.corrections_applied;
    regripping_generation_ = grip_generation_;
    if (answered->event >= 0) {
      EventOutcome& ev = run_.events[static_cast<std::size_t>(answered->event)];
      if (!ev.corrected_ns) ev.corrected_ns = t - event_start_ns_[static_cast<std::size_t>(answered->event)];
    }
    const std::uint64_t done = t + ns_of_seconds(t_.robot_host.regrip_ms / 1e3);
    if (done == t) straighten(t);
    else schedule(ev(done, Event::Kind::regrip_done).with_generation(grip_generation_));
  }

  const Topology& t_;
  TaskConfig edge1_config_, edge2_config_;
  SwitchModel edge1_, edge2_;
  const PoseParams& pose_;
  PortableRandom robot_rng_;  // feedback timing
  PortableRandom gain_rng_;
  DecodeOptions decode_;
  std::uint64_t end_;
  TwinRun run_;
  std::array<std::array<std::optional<LinkDirection>, 2>, 3> links_;
  std::array<std::unique_ptr<PcapWriter>, kCaptureCount> captures_;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> queue_;
  std::uint64_t seq_ = 0;

  std::optional<OperatorTrace> trace_;
  std::optional<PcapReader> capture_;
  std::optional<std::uint64_t> capture_first_ns_;
  std::shared_ptr<const Bytes> next_command_;
  bool operator_armed_ = true;
  std::optional<std::tuple<std::uint16_t, std::uint16_t, bool>> last_corrected_key_;  // (se, es, all_active)
  std::optional<std::uint64_t> last_operator_correction_ns_;

  std::vector<double> gains_;
  GripPose grip_;
  std::uint64_t grip_generation_ = 0, regripping_generation_ = 0;
  int current_event_ = -1;
  std::vector<std::uint64_t> event_start_ns_;
  std::uint64_t feedback_index_ = 0;
  std::vector<FeedbackRecord> feedback_;
  std::array<std::int16_t, 3> command_{};
  std::array<std::int16_t, 3> offset_{};
  std::array<std::int16_t, 3> position_{};
  std::array<std::int16_t, 4> quaternion_{};
};

}  // namespace

TwinResult run_twin(const Topology& topology, OutputDirectory* out_dir) {
  TwinResult r;
  std::vector<TwinVariant> variants{TwinVariant::edge, TwinVariant::no_suppression};
  if (topology.operator_host.baseline) variants.push_back(TwinVariant::operator_baseline);
  for (const TwinVariant v : variants) r.runs.push_back(Twin(topology, v, out_dir).run());
  return r;
}

}  // namespace edgep4
