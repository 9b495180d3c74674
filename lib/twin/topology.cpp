#include "topology.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "error.h"
#include "frame.h"
#include "json_input.h"
#include "model_rules.h"
#include "pcap_io.h"

namespace fs = std::filesystem;

namespace edgep4 {

std::string_view jitter_kind_name(JitterKind k) {
  switch (k) {
    case JitterKind::none: return "none";
    case JitterKind::normal: return "normal";
    case JitterKind::uniform: return "uniform";
    case JitterKind::exponential: return "exponential";
  }
  return "?";
}

std::string_view grip_state_name(GripState g) {
  switch (g) {
    case GripState::straight: return "straight";
    case GripState::tilted: return "tilted";
    case GripState::empty: return "empty";
    case GripState::open: return "open";
  }
  return "?";
}

namespace {

double number_in(const JsonField& parent, const std::string& key, double fallback, double lo, double hi) {
  const std::optional<JsonField> f = parent.find(key);
  if (!f) return fallback;
  const double v = f->as_double();
  if (!(v >= lo && v <= hi)) f->fail(fmt::format("must be in [{}, {}]", lo, hi));
  return v;
}

LinkSpec parse_link(const JsonField& f, const std::string& name) {
  f.expect_only_keys({"delay_us", "jitter", "loss", "bandwidth_mbps"});
  LinkSpec l;
  l.name = name;
  l.delay_us = number_in(f, "delay_us", 0, 0, 10e6);
  l.loss = number_in(f, "loss", 0, 0, 1);
  if (l.loss >= 1) f.at("loss").fail("must be below 1 (a link that loses everything carries no loop)");
  l.bandwidth_mbps = number_in(f, "bandwidth_mbps", 0, 0, 1e6);
  if (l.bandwidth_mbps > 0 && l.bandwidth_mbps < 0.01)
    f.at("bandwidth_mbps").fail("must be 0 (no serialisation delay) or at least 0.01 (10 kbit/s)");
  if (const auto j = f.find("jitter")) {
    j->expect_only_keys({"distribution", "us"});
    const std::string kind = j->get_string("distribution", "normal");
    if (kind == "none") l.jitter = JitterKind::none;
    else if (kind == "normal") l.jitter = JitterKind::normal;
    else if (kind == "uniform") l.jitter = JitterKind::uniform;
    else if (kind == "exponential") l.jitter = JitterKind::exponential;
    else j->at("distribution").fail("must be none, normal, uniform or exponential");
    l.jitter_us = number_in(*j, "us", 0, 0, 10e6);
  }
  return l;
}

GripPose parse_grip(const JsonField& f, bool tilt_allowed_alone) {
  GripPose g;
  const bool has_tilt = f.has("tilt_deg");
  std::string state = f.get_string("grip", has_tilt && tilt_allowed_alone ? "tilted" : "straight");
  if (state == "straight") g.state = GripState::straight;
  else if (state == "tilted") g.state = GripState::tilted;
  else if (state == "empty") g.state = GripState::empty;
  else if (state == "open") g.state = GripState::open;
  else f.at("grip").fail("must be straight, tilted, empty or open");
  if (g.state == GripState::tilted) {
    if (!has_tilt) f.fail("a tilted grip needs tilt_deg");
    g.tilt_deg = number_in(f, "tilt_deg", 0, -90, 90);
    g.offset_mm = number_in(f, "offset_mm", 0, -1000, 1000);
  } else if (has_tilt || f.has("offset_mm")) {
    f.fail(fmt::format("tilt_deg and offset_mm apply to a tilted grip, not to '{}'", state));
  }
  return g;
}

TaskConfig load_switch(const JsonField& switches, const std::string& name, const fs::path& base_dir) {
  const JsonField s = switches.at(name);
  s.expect_only_keys({"tasks"});
  const JsonField tasks = s.at("tasks");
  fs::path file = tasks.as_string();
  if (file.is_relative()) file = base_dir / file;
  TaskConfig c = load_tasks(file);
  // The chain needs both directions through each switch: a frame the forwarding map drops
  // would vanish from the loop.
  const auto to_robot = rules::route(c.forwarding, c.operator_port);
  const auto to_operator = rules::route(c.forwarding, c.robot_port);
  if (to_robot != c.robot_port || to_operator != c.operator_port)
    tasks.fail(fmt::format("{} must forward its operator port {} to its robot port {} and back (its forwarding sends "
                           "{} -> {}, {} -> {})",
                           c.source, c.operator_port, c.robot_port, c.operator_port,
                           to_robot ? std::to_string(*to_robot) : "nothing", c.robot_port,
                           to_operator ? std::to_string(*to_operator) : "nothing"));
  return c;
}

// Every frame of a command capture must be a command the operator could send, in time order:
// checked at load, so a wrong file is named before anything runs.
void check_command_capture(const JsonField& field, const fs::path& file, const Topology& t) {
  std::optional<PcapReader> opened;
  try {
    opened.emplace(file);
  } catch (const InputError& e) {
    field.fail(e.what());
  }
  PcapReader& reader = *opened;
  const DecodeOptions options{{t.edge1.udp_port}, t.edge1.fsr_cells};
  CapturedFrame f;
  DecodedFrame d;
  std::uint64_t n = 0, previous_ns = 0;
  while (reader.next(f)) {
    ++n;
    auto bad = [&](const std::string& why) { field.fail(fmt::format("{}: frame {}: {}", file.string(), n, why)); };
    if (f.bytes.size() < f.original_length) bad("cut by the capture's snap length: it cannot be sent again");
    if (n > 1 && f.timestamp_ns < previous_ns) bad("earlier than the frame before it: commands must be in time order");
    previous_ns = f.timestamp_ns;
    const FrameStatus status = decode_edgep4_frame(f.bytes, options, d);
    if (status != FrameStatus::ok)
      bad(fmt::format("not an EdgeP4 command for edge1 (UDP port {}, {} FSR cells): {}", t.edge1.udp_port,
                      t.edge1.fsr_cells, frame_status_name(status)));
    if (wire::task_id_of(d.coordinates.tid) == t.robot_host.tid)
      bad(fmt::format("task id {} is the robot's feedback tid, not a command", t.robot_host.tid));
  }
  if (n == 0) field.fail(fmt::format("{}: holds no frame", file.string()));
}

OperatorTraceOptions parse_trace(const JsonField& f, const Topology& t) {
  f.expect_only_keys({"task", "rate_hz", "tremor_um", "drift_mm_per_s", "quantum_mm", "jitter_us", "seed", "tid"});
  OperatorTraceOptions o;
  const std::string task = f.get_string("task", "spiral");
  const auto kind = operator_task_from_name(task);
  if (!kind) f.at("task").fail("must be spiral, line or hold");
  o.task = *kind;
  o.seconds = t.seconds;
  o.rate_hz = number_in(f, "rate_hz", 1000, 1, 100000);
  o.update_hz = o.rate_hz;
  o.tremor_um = number_in(f, "tremor_um", o.tremor_um, 0, 10000);
  o.drift_mm_per_s = number_in(f, "drift_mm_per_s", o.drift_mm_per_s, 0, 1000);
  o.quantum_mm = number_in(f, "quantum_mm", o.quantum_mm, 0, 100);
  o.jitter_us = number_in(f, "jitter_us", o.jitter_us, 0, 1e6);
  o.seed = static_cast<std::uint64_t>(f.get_int("seed", static_cast<std::int64_t>(t.seed), 0));
  o.tid = static_cast<std::uint16_t>(f.get_int("tid", 1, 0, 16383));
  o.scales = t.edge1.scales;
  o.fsr_cells = t.edge1.fsr_cells;
  o.start_ns = 0;
  return o;
}

}  // namespace

Topology parse_topology(const std::string& text, const std::string& name, const fs::path& base_dir) {
  const JsonDocument doc = JsonDocument::parse(text, name);
  const JsonField root = doc.root();
  root.expect_only_keys({"description", "seconds", "seed", "switches", "links", "operator", "robot"});
  Topology t;
  t.source = name;
  t.description = root.get_string("description", "");
  t.seconds = number_in(root, "seconds", 5, 0.001, 3600);
  t.seed = static_cast<std::uint64_t>(root.get_int("seed", 1, 0));

  const JsonField switches = root.at("switches");
  switches.expect_only_keys({"edge1", "edge2"});
  t.edge1 = load_switch(switches, "edge1", base_dir);
  t.edge2 = load_switch(switches, "edge2", base_dir);
  if (t.edge1.fsr_cells != t.edge2.fsr_cells || t.edge1.udp_port != t.edge2.udp_port)
    switches.fail(fmt::format("edge1 and edge2 must agree on the header: fsr_cells {} / {}, udp_port {} / {}",
                              t.edge1.fsr_cells, t.edge2.fsr_cells, t.edge1.udp_port, t.edge2.udp_port));
  if (t.edge1.scales.position_units_per_mm != t.edge2.scales.position_units_per_mm ||
      t.edge1.scales.quaternion_units != t.edge2.scales.quaternion_units)
    switches.fail(fmt::format("edge1 ({}) and edge2 ({}) must use the same fixed-point scales: {:g} / {:g} units per mm, "
                              "{:g} / {:g} quaternion units",
                              t.edge1.source, t.edge2.source, t.edge1.scales.position_units_per_mm,
                              t.edge2.scales.position_units_per_mm, t.edge1.scales.quaternion_units,
                              t.edge2.scales.quaternion_units));

  const JsonField links = root.at("links");
  links.expect_only_keys({"operator", "network", "robot"});
  t.operator_link = parse_link(links.at("operator"), "operator");
  t.network_link = parse_link(links.at("network"), "network");
  t.robot_link = parse_link(links.at("robot"), "robot");

  const JsonField op = root.at("operator");
  op.expect_only_keys({"trace", "capture", "baseline"});
  if (op.has("trace") == op.has("capture")) op.fail("needs exactly one of trace and capture");
  if (const auto tr = op.find("trace")) t.operator_host.trace = parse_trace(*tr, t);
  if (const auto c = op.find("capture")) {
    t.operator_host.capture = c->as_string();
    if (t.operator_host.capture.is_relative()) t.operator_host.capture = base_dir / t.operator_host.capture;
  }
  if (const auto b = op.find("baseline")) {
    b->expect_only_keys({"reaction_ms", "retry_ms"});
    OperatorBaseline base;
    base.reaction_ms = number_in(*b, "reaction_ms", 0, 0, 60000);
    base.retry_ms = number_in(*b, "retry_ms", base.retry_ms, 1, 60000);
    t.operator_host.baseline = base;
  }

  const JsonField robot = root.at("robot");
  robot.expect_only_keys({"feedback_hz", "tid", "jitter_us", "regrip_ms", "grip", "events", "contact"});
  RobotHostSpec& r = t.robot_host;
  r.feedback_hz = number_in(robot, "feedback_hz", r.feedback_hz, 1, 100000);
  r.tid = static_cast<std::uint16_t>(robot.get_int("tid", r.tid, 0, 16383));
  r.jitter_us = number_in(robot, "jitter_us", r.jitter_us, 0, 1e6);
  r.regrip_ms = number_in(robot, "regrip_ms", r.regrip_ms, 0, 60000);
  if (const auto g = robot.find("grip")) {
    g->expect_only_keys({"grip", "tilt_deg", "offset_mm"});
    r.initial = parse_grip(*g, true);
  }
  if (const auto ev = robot.find("events")) {
    double previous = -1;
    for (const JsonField& e : ev->items()) {
      e.expect_only_keys({"at_s", "grip", "tilt_deg", "offset_mm"});
      TiltEvent event;
      if (!e.has("at_s")) e.fail("needs at_s");
      event.at_s = number_in(e, "at_s", 0, 0, t.seconds);
      if (event.at_s >= t.seconds) e.at("at_s").fail(fmt::format("must be before the end of the run ({:g} s)", t.seconds));
      if (event.at_s <= previous) e.at("at_s").fail("events must be in increasing time");
      previous = event.at_s;
      event.grip = parse_grip(e, true);
      r.events.push_back(event);
    }
  }

  // The robot's feedback must reach a pose-correction binding on Edge Switch 2, by the
  // switch's own lookup (a port binding wins over a task-id one): its table gives the array
  // the robot carries, and the operator baseline computes the same correction.
  const int bound = rules::BindingIndex(t.edge2).bind_task(r.tid, t.edge2.robot_port);
  if (bound < 0 || t.edge2.bindings[static_cast<std::size_t>(bound)].kind != wire::TaskKind::pose_correction)
    robot.fail(fmt::format("tid {}: edge2 ({}) binds it on its robot port {} to {}, not to a pose_correction binding",
                           r.tid, t.edge2.source, t.edge2.robot_port,
                           bound < 0 ? std::string("nothing")
                                     : fmt::format("'{}' ({})", t.edge2.bindings[static_cast<std::size_t>(bound)].name,
                                                   wire::task_kind_name(t.edge2.bindings[static_cast<std::size_t>(bound)].kind))));
  const std::optional<std::size_t> pose = static_cast<std::size_t>(bound);
  t.pose_binding = *pose;
  r.contact.geometry = t.edge2.bindings[*pose].pose.table.geometry;
  r.contact.seed = t.seed;
  if (const auto c = robot.find("contact")) {
    c->expect_only_keys({"tool_width_mm", "cell_radius_mm", "pressed_counts"});
    r.contact.tool_width_mm = number_in(*c, "tool_width_mm", r.contact.tool_width_mm, 0.01, 1000);
    r.contact.cell_radius_mm = number_in(*c, "cell_radius_mm", r.contact.cell_radius_mm, 0.01, 1000);
    r.contact.pressed_counts = number_in(*c, "pressed_counts", r.contact.pressed_counts, 0, 1023);
  }
  if (t.operator_host.trace && t.operator_host.trace->tid == r.tid)
    op.at("trace").fail(fmt::format("tid {} is the robot's feedback tid: commands need another", r.tid));
  if (const auto c = op.find("capture")) check_command_capture(*c, t.operator_host.capture, t);
  return t;
}

Topology load_topology(const fs::path& file) {
  return parse_topology(read_text_file(file), file.string(), file.parent_path());
}

}  // namespace edgep4
