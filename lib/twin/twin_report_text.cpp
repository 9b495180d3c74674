#include <fmt/format.h>

#include "report_output.h"
#include "twin_report.h"

namespace edgep4 {

std::string grip_text(const GripPose& g) {
  if (g.state == GripState::tilted)
    return g.offset_mm != 0 ? fmt::format("tilted {:g} deg, {:g} mm", g.tilt_deg, g.offset_mm)
                            : fmt::format("tilted {:g} deg", g.tilt_deg);
  return std::string(grip_state_name(g.state));
}

std::string time_after_text(const std::optional<std::uint64_t>& ns) {
  return ns ? format_duration_ns(static_cast<double>(*ns)) : "-";
}

double SuppressionFigures::reduction_percent() const {
  return without_frames ? 100.0 * (1.0 - static_cast<double>(with_frames) / static_cast<double>(without_frames)) : 0.0;
}

SuppressionFigures suppression_figures(const TwinResult& result) {
  SuppressionFigures f;
  const LinkCounts& with = result.find(TwinVariant::edge)->links[1].directions[kTowardRobot];
  const LinkCounts& without = result.find(TwinVariant::no_suppression)->links[1].directions[kTowardRobot];
  f.with_frames = with.commands;
  f.with_bytes = with.command_bytes;
  f.without_frames = without.commands;
  f.without_bytes = without.command_bytes;
  return f;
}

namespace {

std::string link_text(const LinkSpec& l) {
  std::string s = fmt::format("{} {}", l.name, format_duration_ns(l.delay_us * 1e3));
  if (l.jitter != JitterKind::none)
    s += fmt::format(" + {} jitter {}", jitter_kind_name(l.jitter), format_duration_ns(l.jitter_us * 1e3));
  if (l.loss > 0) s += fmt::format(", loss {:g} %", l.loss * 100);
  if (l.bandwidth_mbps > 0) s += fmt::format(", {:g} Mbit/s", l.bandwidth_mbps);
  return s;
}

std::string distribution_line(const LogLinearHistogram& h) {
  const DistributionSummary d = summarize(h);
  if (d.count == 0) return "none";
  auto t = [](std::uint64_t v) { return format_duration_ns(static_cast<double>(v)); };
  return fmt::format("{} matched, min {}, p50 {}, p99 {}, max {}", d.count, t(d.min), t(d.p50), t(d.p99), t(d.max));
}

}  // namespace

std::string render_twin_text(const Topology& topology, const TwinResult& result) {
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "twin {}: {:g} s, seed {}\n", topology.source, topology.seconds, topology.seed);
  if (!topology.description.empty()) fmt::format_to(out, "  {}\n", topology.description);
  fmt::format_to(out, "  links: {}; {}; {}\n", link_text(topology.operator_link), link_text(topology.network_link),
                 link_text(topology.robot_link));
  const TwinRun& edge = *result.find(TwinVariant::edge);
  const TwinRun* base = result.find(TwinVariant::operator_baseline);

  s += "\nPose-correction loop at the robot host (feedback sent -> correction received, same SID)\n";
  fmt::format_to(out, "  edge correction   : {}\n", distribution_line(edge.loop_ns));
  if (base) fmt::format_to(out, "  operator baseline : {}\n", distribution_line(base->operator_loop_ns));

  if (!edge.events.empty()) {
    s += "\nGrip events: time from the event to the corrected pose at the robot\n";
    fmt::format_to(out, "  {:>8}  {:<20}  {:>12}  {:>12}  {:>14}", "at", "grip", "edge", "straight",
                   "operator told");
    if (base) fmt::format_to(out, "  {:>12}  {:>12}", "baseline", "straight");
    s += "\n";
    for (std::size_t i = 0; i < edge.events.size(); ++i) {
      const EventOutcome& e = edge.events[i];
      fmt::format_to(out, "  {:>8}  {:<20}  {:>12}  {:>12}  {:>14}", fmt::format("{:.3f} s", e.event.at_s),
                     grip_text(e.event.grip), time_after_text(e.corrected_ns), time_after_text(e.straight_ns), time_after_text(e.operator_told_ns));
      if (base)
        fmt::format_to(out, "  {:>12}  {:>12}", time_after_text(base->events[i].corrected_ns), time_after_text(base->events[i].straight_ns));
      s += "\n";
    }
  }

  const SuppressionFigures f = suppression_figures(result);
  s += "\nOperator commands on the network link (Edge Switch 1 -> Edge Switch 2)\n";
  fmt::format_to(out, "  with tremor suppression    : {:>8} frames {:>10} bytes\n", f.with_frames, f.with_bytes);
  fmt::format_to(out, "  without tremor suppression : {:>8} frames {:>10} bytes\n", f.without_frames, f.without_bytes);
  fmt::format_to(out, "  reduction                  : {:.1f} % of the frames\n", f.reduction_percent());

  s += "\nFrames (sent / lost per link, both directions)\n";
  for (const TwinRun& r : result.runs) {
    fmt::format_to(out, "  {:<18}", twin_variant_name(r.variant));
    for (const LinkReport& l : r.links)
      fmt::format_to(out, " {} {}/{}", l.name, l.directions[0].frames + l.directions[1].frames,
                     l.directions[0].lost + l.directions[1].lost);
    fmt::format_to(out, "; corrections at the robot {} ({} applied)", r.corrections_received, r.corrections_applied);
    if (r.variant == TwinVariant::operator_baseline)
      fmt::format_to(out, ", sent by the operator {}", r.operator_corrections_sent);
    if (r.unconnected_port_frames) fmt::format_to(out, ", {} to unconnected ports", r.unconnected_port_frames);
    for (std::size_t sw = 0; sw < 2; ++sw)
      for (const auto& [reason, n] : r.switch_drops[sw]) fmt::format_to(out, ", edge{} dropped {} ({})", sw + 1, n, reason);
    s += "\n";
  }
  return s;
}

}  // namespace edgep4
