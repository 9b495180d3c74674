#include <cmath>

#include "report_output.h"
#include "twin_report.h"

namespace edgep4 {

namespace {
using nlohmann::json;

json optional_ns(const std::optional<std::uint64_t>& ns) { return ns ? json(*ns) : json(nullptr); }

json grip_json(const GripPose& g) {
  json j{{"grip", grip_state_name(g.state)}};
  if (g.state == GripState::tilted) {
    j["tilt_deg"] = g.tilt_deg;
    j["offset_mm"] = g.offset_mm;
  }
  return j;
}

json link_spec_json(const LinkSpec& l) {
  return {{"delay_us", l.delay_us},
          {"jitter", {{"distribution", jitter_kind_name(l.jitter)}, {"us", l.jitter_us}}},
          {"loss", l.loss},
          {"bandwidth_mbps", l.bandwidth_mbps}};
}

json counts_json(const LinkCounts& c) {
  return {{"frames", c.frames}, {"bytes", c.bytes}, {"lost", c.lost}, {"queue_drops", c.queue_drops}, {"commands", c.commands},
          {"command_bytes", c.command_bytes}};
}

json run_json(const TwinRun& r) {
  json links = json::object();
  for (const LinkReport& l : r.links)
    links[l.name] = {{"toward_robot", counts_json(l.directions[kTowardRobot])},
                     {"toward_operator", counts_json(l.directions[kTowardOperator])}};
  json events = json::array();
  for (const EventOutcome& e : r.events) {
    json j = grip_json(e.event.grip);
    j["at_s"] = e.event.at_s;
    j["corrected_after_ns"] = optional_ns(e.corrected_ns);
    j["straight_after_ns"] = optional_ns(e.straight_ns);
    j["operator_told_after_ns"] = optional_ns(e.operator_told_ns);
    events.push_back(std::move(j));
  }
  return {{"links", std::move(links)},
          {"commands_sent", r.commands_sent},
          {"commands_received", r.commands_received},
          {"feedback_sent", r.feedback_sent},
          {"feedback_received", r.feedback_received},
          {"corrections_received", r.corrections_received},
          {"corrections_applied", r.corrections_applied},
          {"operator_corrections_sent", r.operator_corrections_sent},
          {"unconnected_port_frames", r.unconnected_port_frames},
          {"switch_drops", {{"edge1", r.switch_drops[0]}, {"edge2", r.switch_drops[1]}}},
          {"in_flight_at_end", r.in_flight_at_end},
          {"loop", {{"feedback", r.feedback_sent},
                    {"corrections", r.loop_matched + r.clones_without_feedback},
                    {"matched", r.loop_matched},
                    {"clones_without_feedback", r.clones_without_feedback},
                    {"delay_ns", distribution_json(summarize(r.loop_ns))}}},
          {"operator_loop", {{"delay_ns", distribution_json(summarize(r.operator_loop_ns))}}},
          {"events", std::move(events)}};
}

}  // namespace

nlohmann::json twin_to_json(const Topology& t, const TwinResult& result) {
  json runs = json::object();
  for (const TwinRun& r : result.runs) runs[std::string(twin_variant_name(r.variant))] = run_json(r);
  const SuppressionFigures f = suppression_figures(result);
  return {{"format", "edgep4.twin/1"},
          {"topology", t.source},
          {"description", t.description},
          {"seconds", t.seconds},
          {"seed", t.seed},
          {"links", {{"operator", link_spec_json(t.operator_link)},
                     {"network", link_spec_json(t.network_link)},
                     {"robot", link_spec_json(t.robot_link)}}},
          {"network_commands", {{"with_suppression", {{"frames", f.with_frames}, {"bytes", f.with_bytes}}},
                                {"without_suppression", {{"frames", f.without_frames}, {"bytes", f.without_bytes}}},
                                {"reduction_percent", f.reduction_percent()}}},
          {"runs", std::move(runs)}};
}

}  // namespace edgep4
