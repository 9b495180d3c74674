#include <fmt/format.h>

#include "report_output.h"
#include "svg_plot.h"

namespace edgep4 {

namespace {

const std::vector<std::string> kColors{"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};

std::string ns_label(double v) { return format_duration_ns(v); }

std::string cell(const std::string& s) { return "<td>" + html_escape(s) + "</td>"; }
std::string num(const std::string& s) { return "<td class=\"n\">" + html_escape(s) + "</td>"; }

std::string distribution_header(const std::string& first) {
  return "<tr><th>" + html_escape(first) +
         "</th><th>count</th><th>min</th><th>p50</th><th>p90</th><th>p99</th><th>p99.9</th><th>max</th><th>mean</th>"
         "<th>stddev</th></tr>\n";
}

std::string distribution_row(const std::string& name, const DistributionSummary& d) {
  std::string r = "<tr>" + cell(name) + num(fmt::format("{}", d.count));
  if (d.count == 0) {
    for (int i = 0; i < 8; ++i) r += num("-");
  } else {
    for (std::uint64_t v : {d.min, d.p50, d.p90, d.p99, d.p99_9, d.max}) r += num(ns_label(static_cast<double>(v)));
    r += num(ns_label(d.mean)) + num(ns_label(d.stddev));
  }
  return r + "</tr>\n";
}

}  // namespace

std::string render_analysis_html(const AnalysisReport& rep) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<link rel=\"icon\" href=\"data:,\">\n<title>edgep4 analyze report</title>\n"
       // Records script errors into the page, so a headless browser's DOM dump shows them.
       "<script>window.addEventListener('error', function (e) { document.documentElement.setAttribute("
       "'data-errors', (Number(document.documentElement.getAttribute('data-errors') || 0) + 1).toString()); });"
       "</script>\n"
       "<style>\nbody{font-family:sans-serif;margin:24px;color:#222;max-width:1200px}\n"
       "table{border-collapse:collapse;margin:8px 0 16px}th,td{border:1px solid #ccc;padding:3px 8px}\n"
       "th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
       ".plots{display:flex;flex-wrap:wrap;gap:12px}.note{color:#555;font-size:90%}\n</style>\n</head>\n<body>\n";
  std::string ports;
  for (auto p : rep.udp_ports) ports += (ports.empty() ? "" : ", ") + std::to_string(p);
  h += fmt::format("<h1>edgep4 analyze</h1>\n<p class=\"note\">edgep4 {}, config {}, UDP destination ports {}, {} FSR "
                   "cells{}. Percentiles: nearest rank; exact below {} ns, otherwise at most {:.2f} % below the true "
                   "value.</p>\n",
                   html_escape(rep.version), html_escape(rep.config_source), ports, rep.fsr_cells,
                   html_escape(fsr_cells_origin(rep)),
                   LogLinearHistogram::kExactBelow, rep.relative_error_bound * 100);

  h += "<h2>Captures</h2>\n<table>\n<tr><th>file</th><th>role</th><th>frames</th><th>decoded</th><th>telemetry</th>"
       "<th>span</th><th>clock</th><th>not decoded</th></tr>\n";
  for (const auto& c : rep.captures) {
    const std::string reasons = undecodable_reasons(c);
    h += "<tr>" + cell(file_name(c.file)) + cell(c.role) + num(fmt::format("{}", c.frames)) +
         num(fmt::format("{}", c.decoded)) + num(fmt::format("{}", c.with_telemetry)) +
         num(ns_label(static_cast<double>(c.frames ? c.last_ns - c.first_ns : 0))) + cell(c.clock) +
         cell(reasons.empty() ? "none" : reasons) + "</tr>\n";
  }
  h += "</table>\n";
  if (rep.decoded_frames == 0)
    h += "<p><strong>No EdgeP4 frames matched</strong> (UDP destination ports " + ports + "); nothing to report.</p>\n";

  h += "<h2>Switch residence time</h2>\n<p class=\"note\">egress_ts &minus; ingress_ts of the telemetry header, in "
       "the clock each capture is configured with.</p>\n<table>\n" + distribution_header("class");
  for (const auto& g : rep.residence_by_class)
    h += distribution_row(std::string(traffic_class_name(g.traffic_class)), g.residence_ns);
  h += "</table>\n<table>\n" + distribution_header("ingress -> egress port");
  for (const auto& g : rep.residence_by_port_pair)
    h += distribution_row(fmt::format("{} -> {}", g.ingress_port, g.egress_port), g.residence_ns);
  h += "</table>\n";
  std::size_t k = 0;
  for (const auto& g : rep.residence_by_class) {
    const std::string name(traffic_class_name(g.traffic_class));
    SvgAxes hist{"Residence time histogram: " + name, "residence time", "frames", ns_label, nullptr, false};
    SvgAxes cdf{"Residence time CDF: " + name, "residence time", "fraction of frames", ns_label, nullptr, false};
    const std::string& color = kColors[k++ % kColors.size()];
    h += "<div class=\"plots\">\n" + svg_histogram(g.residence_ns.bins, hist, color) +
         svg_cdf({{name, g.residence_ns.bins}}, cdf, {color}) + "</div>\n";
  }

  h += "<h2>Pose-correction loop at the robot host</h2>\n";
  h += fmt::format("<p>feedback frames {}, corrections {}, matched by SID {}, corrections without feedback {}</p>\n",
                   rep.loop.feedback, rep.loop.corrections, rep.loop.matched, rep.loop.corrections_without_feedback);
  h += "<table>\n" + distribution_header("") + distribution_row("feedback -> correction", rep.loop.delay_ns) +
       "</table>\n";
  h += "<div class=\"plots\">\n" +
       svg_cdf({{"delay", rep.loop.delay_ns.bins}},
               {"Pose-correction loop delay CDF", "delay", "fraction of corrections", ns_label, nullptr, false},
               {kColors[0]}) +
       "</div>\n";

  h += "<h2>Tremor suppression</h2>\n<table>\n<tr><th>capture</th><th>seen</th><th>discarded</th><th>counted by</th>"
       "<th>duration</th><th>frame</th><th>rate</th><th>reduction</th><th>drawing length</th></tr>\n";
  for (const auto& t : rep.tremor) {
    h += "<tr>" + cell(file_name(rep.captures[t.capture].file)) + num(fmt::format("{}", t.seen)) +
         num(fmt::format("{}", t.discarded)) + cell(t.has_before ? "before/after" : "SID gaps") +
         num(fmt::format("{:.3f} s", t.duration_s)) + num(fmt::format("{:.0f} B", t.frame_bytes)) +
         num(fmt::format("{:.1f} kbps", t.rate_kbps)) + num(fmt::format("{:.2f} %", t.reduction_pct)) +
         num(fmt::format("{:.1f} mm", t.drawing_length_mm)) + "</tr>\n";
    if (t.has_before)
      h += "<tr>" + cell(file_name(rep.captures[t.before_capture].file) + " (before)") +
           num(fmt::format("{}", t.before_seen)) + num("0") + cell("-") + num(fmt::format("{:.3f} s", t.duration_s)) +
           num("") + num(fmt::format("{:.1f} kbps", t.before_rate_kbps)) + num("") +
           num(fmt::format("{:.1f} mm", t.before_drawing_length_mm)) + "</tr>\n";
  }
  h += "</table>\n<div class=\"plots\">\n";
  for (const auto& t : rep.tremor) {
    std::vector<SvgSeries> series;
    if (t.has_before) series.push_back({"before suppression", "#bbbbbb", {}});
    for (const auto& p : t.before_trajectory) series.front().points.emplace_back(p.x_mm, p.y_mm);
    SvgSeries after{t.has_before ? "after suppression" : "received", kColors[0], {}};
    for (const auto& p : t.trajectory) after.points.emplace_back(p.x_mm, p.y_mm);
    series.push_back(std::move(after));
    h += svg_lines(series, {"x-y trajectory: " + file_name(rep.captures[t.capture].file), "x (mm)", "y (mm)", nullptr,
                            nullptr, true});
  }
  h += "</div>\n";

  h += "<h2>Stream health</h2>\n<table>\n<tr><th>capture</th><th>class</th><th>flow</th><th>frames</th>"
       "<th>missing</th><th>loss</th><th>duplicates</th><th>reordered</th><th>delta p50</th><th>delta p99</th>"
       "<th>delta max</th><th>RFC 3550 jitter</th></tr>\n";
  for (const auto& s : rep.streams) {
    const auto& ia = s.interarrival_ns;
    auto t = [&](std::uint64_t v) { return ia.count ? ns_label(static_cast<double>(v)) : std::string("-"); };
    h += "<tr>" + cell(file_name(rep.captures[s.capture].file)) + cell(std::string(traffic_class_name(s.traffic_class))) +
         cell(fmt::format("{}:{} -> {}:{}", format_ipv4(s.src_ip), s.src_port, format_ipv4(s.dst_ip), s.dst_port)) +
         num(fmt::format("{}", s.frames)) + num(fmt::format("{}", s.missing)) + num(fmt::format("{:.2f} %", s.loss_pct)) +
         num(fmt::format("{}", s.duplicates)) + num(fmt::format("{}", s.reordered)) + num(t(ia.p50)) + num(t(ia.p99)) +
         num(t(ia.max)) + num(ns_label(s.jitter_rfc3550_ns)) + "</tr>\n";
  }
  h += "</table>\n<p class=\"note\">delta = plain inter-arrival time; jitter = RFC 3550 interarrival jitter with the "
       "sender clock taken as SID &times; nominal period.</p>\n";
  for (const auto& s : rep.streams)
    if (s.sender_period_ns) h += "<p class=\"note\">" + html_escape(sender_period_note(rep, s)) + "</p>\n";
  h += "<script>document.documentElement.setAttribute('data-rendered', 'yes');</script>\n</body>\n</html>\n";
  return h;
}

}  // namespace edgep4
