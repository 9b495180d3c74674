#include <fmt/format.h>

#include <cmath>

#include "report_output.h"
#include "svg_plot.h"
#include "twin_report.h"

namespace edgep4 {

namespace {

const std::array<const char*, 3> kRunColors{"#1f77b4", "#2ca02c", "#d62728"};  // edge, no_suppression, baseline

const char* color_of(TwinVariant v) { return kRunColors[static_cast<std::size_t>(v)]; }

std::string td(const std::string& s, bool number = false) {
  return std::string(number ? "<td class=\"n\">" : "<td>") + html_escape(s) + "</td>";
}

// Tilt while no tool is held is not an angle: the plot shows it at 0 and the table says so.
SvgSeries tilt_series(const TwinRun& r) {
  SvgSeries s{std::string(twin_variant_name(r.variant)), color_of(r.variant), {}};
  for (const auto& [t, deg] : r.tilt_deg) s.points.emplace_back(t, std::isnan(deg) ? 0.0 : deg);
  return s;
}

// At most this many points per timeline: bins are merged (summed) beyond it, so an hour-long
// run draws as fast as a five-second one.
constexpr std::size_t kMaxTimelinePoints = 2000;

std::vector<std::pair<double, double>> merged_bins(const std::vector<std::uint64_t>& bins, bool cumulative) {
  const std::size_t per_point = std::max<std::size_t>(1, (bins.size() + kMaxTimelinePoints - 1) / kMaxTimelinePoints);
  std::vector<std::pair<double, double>> out;
  double total = 0;
  for (std::size_t i = 0; i < bins.size(); i += per_point) {
    double sum = 0;
    for (std::size_t j = i; j < std::min(bins.size(), i + per_point); ++j) sum += static_cast<double>(bins[j]);
    total += sum;
    out.emplace_back(static_cast<double>(i * kTimelineBinNs) * 1e-9, cumulative ? total : sum);
  }
  return out;
}

SvgSeries corrections_series(const TwinRun& r) {
  return {std::string(twin_variant_name(r.variant)), color_of(r.variant), merged_bins(r.corrections_per_bin, true)};
}

SvgSeries traffic_series(const TwinRun& r) {
  return {std::string(twin_variant_name(r.variant)), color_of(r.variant), merged_bins(r.network_commands_per_bin, false)};
}

std::string loop_row(const std::string& name, const LogLinearHistogram& h) {
  const DistributionSummary d = summarize(h);
  std::string r = "<tr>" + td(name) + td(std::to_string(d.count), true);
  for (std::uint64_t v : {d.min, d.p50, d.p99, d.max}) r += td(d.count ? format_duration_ns(static_cast<double>(v)) : "-", true);
  return r + "</tr>\n";
}

}  // namespace

std::string render_twin_html(const Topology& t, const TwinResult& result) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<link rel=\"icon\" href=\"data:,\">\n<title>edgep4 twin report</title>\n"
       "<style>\nbody{font-family:sans-serif;margin:24px;color:#222;max-width:1200px}\n"
       "table{border-collapse:collapse;margin:8px 0 16px}th,td{border:1px solid #ccc;padding:3px 8px}\n"
       "th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
       ".plots{display:flex;flex-wrap:wrap;gap:12px}.note{color:#555;font-size:90%}\n</style>\n</head>\n<body>\n";
  h += fmt::format("<h1>edgep4 twin</h1>\n<p class=\"note\">{}: {:g} s, seed {}. {}</p>\n", html_escape(t.source),
                   t.seconds, t.seed, html_escape(t.description));

  const TwinRun& edge = *result.find(TwinVariant::edge);
  const TwinRun* base = result.find(TwinVariant::operator_baseline);
  h += "<h2>Pose-correction loop</h2>\n<table>\n<tr><th>feedback sent -> correction received</th><th>count</th>"
       "<th>min</th><th>p50</th><th>p99</th><th>max</th></tr>\n";
  h += loop_row("edge correction (clone)", edge.loop_ns);
  if (base) h += loop_row("operator baseline", base->operator_loop_ns);
  h += "</table>\n";
  h += "<h2>Grip events</h2>\n<table>\n<tr><th>at</th><th>grip</th><th>edge: corrected after</th>"
       "<th>edge: straight after</th><th>edge: operator told after</th>";
  if (base) h += "<th>baseline: corrected after</th><th>baseline: straight after</th>";
  h += "</tr>\n";
  for (std::size_t i = 0; i < edge.events.size(); ++i) {
    const EventOutcome& e = edge.events[i];
    h += "<tr>" + td(fmt::format("{:.3f} s", e.event.at_s), true) + td(grip_text(e.event.grip)) + td(time_after_text(e.corrected_ns), true) +
         td(time_after_text(e.straight_ns), true) + td(time_after_text(e.operator_told_ns), true);
    if (base) h += td(time_after_text(base->events[i].corrected_ns), true) + td(time_after_text(base->events[i].straight_ns), true);
    h += "</tr>\n";
  }
  h += "</table>\n";

  const SuppressionFigures f = suppression_figures(result);
  h += fmt::format("<h2>Network link</h2>\n<table>\n<tr><th>operator commands</th><th>frames</th><th>bytes</th></tr>\n"
                   "<tr>{}{}{}</tr>\n<tr>{}{}{}</tr>\n</table>\n<p class=\"note\">{:.1f} % fewer command frames cross "
                   "the network with tremor suppression.</p>\n",
                   td("with tremor suppression"), td(std::to_string(f.with_frames), true),
                   td(std::to_string(f.with_bytes), true), td("without"), td(std::to_string(f.without_frames), true),
                   td(std::to_string(f.without_bytes), true), f.reduction_percent());

  h += "<h2>Frames</h2>\n<table>\n<tr><th>run</th>";
  for (const LinkReport& l : edge.links) h += "<th>" + html_escape(l.name) + " link: sent / lost</th>";
  h += "<th>corrections received / applied</th><th>dropped by a switch</th></tr>\n";
  for (const TwinRun& r : result.runs) {
    h += "<tr>" + td(std::string(twin_variant_name(r.variant)));
    for (const LinkReport& l : r.links)
      h += td(fmt::format("{} / {}", l.directions[0].frames + l.directions[1].frames,
                          l.directions[0].lost + l.directions[1].lost), true);
    std::uint64_t drops = 0;
    for (const auto& by_reason : r.switch_drops)
      for (const auto& [reason, n] : by_reason) drops += n;
    h += td(fmt::format("{} / {}", r.corrections_received, r.corrections_applied), true) + td(std::to_string(drops), true) +
         "</tr>\n";
  }
  h += "</table>\n";

  std::vector<SvgSeries> tilt, corrections, traffic;
  for (const TwinRun& r : result.runs) {
    if (r.variant != TwinVariant::no_suppression) {
      tilt.push_back(tilt_series(r));
      corrections.push_back(corrections_series(r));
    }
    if (r.variant != TwinVariant::operator_baseline) traffic.push_back(traffic_series(r));
  }
  h += "<h2>Timeline</h2>\n<div class=\"plots\">\n";
  h += svg_lines(tilt, {"Tool tilt in the gripper", "time (s)", "tilt (deg)", nullptr, nullptr});
  h += svg_lines(corrections, {"Corrections received by the robot", "time (s)", "corrections", nullptr, nullptr});
  const std::size_t bins = edge.network_commands_per_bin.size();
  const std::size_t merged = std::max<std::size_t>(1, (bins + kMaxTimelinePoints - 1) / kMaxTimelinePoints);
  h += svg_lines(traffic, {fmt::format("Commands entering the network link per {} ms", merged * kTimelineBinNs / 1'000'000),
                           "time (s)", "frames", nullptr, nullptr});
  h += "</div>\n<p class=\"note\">No tool held (grip empty or open) is drawn at 0 deg.</p>\n</body>\n</html>\n";
  return h;
}

}  // namespace edgep4
