#include "report_output.h"

namespace edgep4 {

using nlohmann::json;

json distribution_json(const DistributionSummary& d) {
  json j;
  j["count"] = d.count;
  const bool any = d.count > 0;
  auto v = [&](std::uint64_t x) { return any ? json(x) : json(nullptr); };
  j["min"] = v(d.min);
  j["p50"] = v(d.p50);
  j["p90"] = v(d.p90);
  j["p99"] = v(d.p99);
  j["p99_9"] = v(d.p99_9);
  j["max"] = v(d.max);
  j["mean"] = any ? json(d.mean) : json(nullptr);
  j["stddev"] = any ? json(d.stddev) : json(nullptr);
  j["exact"] = d.exact;
  json bins = json::array();
  for (const auto& b : d.bins) bins.push_back({b.lower, b.upper, b.count});
  j["histogram"] = std::move(bins);
  return j;
}

nlohmann::json analysis_to_json(const AnalysisReport& rep) {
  json j;
  j["schema"] = "edgep4.analyze/1";
  j["edgep4_version"] = rep.version;
  j["config"] = {{"source", rep.config_source},
                 {"udp_ports", rep.udp_ports},
                 {"fsr_cells", rep.fsr_cells},
                 {"fsr_cells_from", rep.fsr_cells_from},
                 {"nominal_period_ns", rep.nominal_period_ns}};
  j["percentiles"] = {{"method", "nearest_rank"},
                      {"exact_below_ns", LogLinearHistogram::kExactBelow},
                      {"relative_error_bound", rep.relative_error_bound}};
  j["decoded_frames"] = rep.decoded_frames;

  json captures = json::array();
  for (const auto& c : rep.captures) {
    json undecodable = json::object();
    for (std::size_t i = 1; i < kFrameStatusCount; ++i)
      undecodable[std::string(frame_status_name(static_cast<FrameStatus>(i)))] = c.undecodable[i];
    json by_class = json::object();
    for (TrafficClass cls : kTrafficClasses)
      by_class[std::string(traffic_class_name(cls))] = c.by_class[static_cast<std::size_t>(cls)];
    captures.push_back({{"file", c.file},
                        {"role", c.role},
                        {"clock", c.clock},
                        {"frames", c.frames},
                        {"captured_bytes", c.captured_bytes},
                        {"decoded", c.decoded},
                        {"with_telemetry", c.with_telemetry},
                        {"first_ns", c.first_ns},
                        {"last_ns", c.last_ns},
                        {"undecodable", undecodable},
                        {"by_class", by_class},
                        {"unknown_telemetry_version", c.unknown_telemetry_version},
                        {"implausible_residence", c.implausible_residence},
                        {"streams_not_tracked", c.streams_not_tracked}});
  }
  j["captures"] = std::move(captures);

  json by_class = json::object();
  for (const auto& g : rep.residence_by_class)
    by_class[std::string(traffic_class_name(g.traffic_class))] = {{"residence_ns", distribution_json(g.residence_ns)}};
  json by_pair = json::array();
  for (const auto& g : rep.residence_by_port_pair)
    by_pair.push_back({{"ingress_port", g.ingress_port},
                       {"egress_port", g.egress_port},
                       {"residence_ns", distribution_json(g.residence_ns)}});
  j["residence"] = {{"by_class", by_class}, {"by_port_pair", by_pair}, {"port_pairs_not_tracked", rep.port_pairs_not_tracked}};

  j["loop"] = {{"feedback", rep.loop.feedback},
               {"corrections", rep.loop.corrections},
               {"matched", rep.loop.matched},
               {"corrections_without_feedback", rep.loop.corrections_without_feedback},
               {"delay_ns", distribution_json(rep.loop.delay_ns)}};

  json tremor = json::array();
  for (const auto& t : rep.tremor) {
    auto path = [](const std::vector<TrajectoryPoint>& pts) {
      json a = json::array();
      for (const auto& p : pts) a.push_back({p.x_mm, p.y_mm});
      return a;
    };
    json e = {{"capture", rep.captures[t.capture].file},
              {"seen", t.seen},
              {"discarded", t.discarded},
              {"discarded_method", t.has_before ? "before_after" : "sid_gaps"},
              {"discarded_sid_gaps", t.discarded_sid_gaps},
              {"sender_sids", t.sender_sids},
              {"duration_s", t.duration_s},
              {"frame_bytes", t.frame_bytes},
              {"rate_kbps", t.rate_kbps},
              {"reduction_pct", t.reduction_pct},
              {"drawing_length_mm", t.drawing_length_mm},
              {"trajectory_xy_mm", path(t.trajectory)}};
    if (t.has_before) {
      e["before"] = {{"capture", rep.captures[t.before_capture].file},
                     {"seen", t.before_seen},
                     {"rate_kbps", t.before_rate_kbps},
                     {"drawing_length_mm", t.before_drawing_length_mm},
                     {"trajectory_xy_mm", path(t.before_trajectory)}};
      e["discarded_exact"] = t.discarded_exact;
      e["after_not_in_before"] = t.after_not_in_before;
    }
    tremor.push_back(std::move(e));
  }
  j["tremor"] = std::move(tremor);

  json streams = json::array();
  for (const auto& s : rep.streams) {
    streams.push_back({{"capture", rep.captures[s.capture].file},
                       {"class", traffic_class_name(s.traffic_class)},
                       {"src", format_ipv4(s.src_ip) + ":" + std::to_string(s.src_port)},
                       {"dst", format_ipv4(s.dst_ip) + ":" + std::to_string(s.dst_port)},
                       {"frames", s.frames},
                       {"expected", s.expected},
                       {"missing", s.missing},
                       {"loss_pct", s.loss_pct},
                       {"duplicates", s.duplicates},
                       {"reordered", s.reordered},
                       {"first_sid", s.first_sid},
                       {"last_sid", s.last_sid},
                       {"interarrival_ns", distribution_json(s.interarrival_ns)},
                       {"jitter_rfc3550_ns", s.jitter_rfc3550_ns}});
    if (s.sender_period_ns) streams.back()["sender_period_ns"] = *s.sender_period_ns;
  }
  j["streams"] = std::move(streams);
  return j;
}

}  // namespace edgep4
