#include <fmt/format.h>

#include "pose_report.h"
#include "svg_plot.h"

namespace edgep4 {

namespace {

const std::string kCorrectColor = "#2ca02c", kGripOkColor = "#d62728", kGripUncertainColor = "#bcbd22", kNoContactColor = "#7f7f7f",
                  kNoEntryColor = "#ff7f0e", kMedianColor = "#1f77b4", kWorstColor = "#9467bd";

std::string cell(const std::string& s) { return "<td>" + html_escape(s) + "</td>"; }
std::string num(const std::string& s) { return "<td class=\"n\">" + html_escape(s) + "</td>"; }
std::string percent_label(double v) { return fmt::format("{:g} %", v); }

SvgSeries share_series(const PoseSweepSummary& s, PoseOutcome o, const std::string& color) {
  SvgSeries series{std::string(pose_outcome_name(o)), color, {}};
  for (const auto& row : s.by_angle) series.points.emplace_back(row.angle_deg, row.share(o) * 100);
  return series;
}

std::string outcome_plot(const PoseSweepSummary& s) {
  return svg_lines({share_series(s, PoseOutcome::correct, kCorrectColor),
                    share_series(s, PoseOutcome::grip_ok, kGripOkColor),
                    share_series(s, PoseOutcome::grip_uncertain, kGripUncertainColor),
                    share_series(s, PoseOutcome::no_contact, kNoContactColor),
                    share_series(s, PoseOutcome::no_entry, kNoEntryColor)},
                   {"What the switch does, by tilt (all offsets)", "tilt (deg)", "closed frames", nullptr,
                    percent_label});
}

std::string residual_plot(const PoseSweepSummary& s) {
  SvgSeries median{"median |residual tilt|", kMedianColor, {}}, worst{"worst |residual tilt|", kWorstColor, {}};
  for (const auto& row : s.by_angle) {
    if (!row.residual_deg.count) continue;
    median.points.emplace_back(row.angle_deg, row.residual_deg.median);
    worst.points.emplace_back(row.angle_deg, row.residual_deg.worst);
  }
  return svg_lines({median, worst}, {"Residual tilt of the corrections sent", "tilt (deg)", "deg", nullptr, nullptr});
}

std::string detection_heatmap(const PoseSweep& sweep) {
  SvgHeatMap map;
  map.xs = sweep.options.angles_deg;
  map.ys = sweep.options.offsets_mm;
  map.values.assign(map.xs.size() * map.ys.size(), 0.0);
  const std::size_t offsets = map.ys.size();
  for (std::size_t a = 0; a < map.xs.size(); ++a)
    for (std::size_t k = 0; k < offsets; ++k) {
      const PoseSweepPoint& p = sweep.points[a * offsets + k];
      const std::uint64_t n = p.closed_frames();
      map.values[k * map.xs.size() + a] =
          n ? static_cast<double>(p.count(PoseOutcome::correct)) / static_cast<double>(n) : 0.0;
    }
  return svg_heatmap(map, {"Corrected share over tilt and offset", "tilt (deg)", "offset (mm)", nullptr, nullptr},
                     kCorrectColor, "share of closed frames corrected (white 0 %, full colour 100 %)");
}

}  // namespace

std::string render_pose_sweep_html(const PoseSweep& sweep, const PoseSweepSummary& s) {
  const Geometry& g = sweep.geometry;
  const GripTraceOptions& c = sweep.options.contact;
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<link rel=\"icon\" href=\"data:,\">\n<title>edgep4 evaluate pose</title>\n"
       "<style>\nbody{font-family:sans-serif;margin:24px;color:#222;max-width:1200px}\n"
       "table{border-collapse:collapse;margin:8px 0 16px}th,td{border:1px solid #ccc;padding:3px 8px}\n"
       "th{background:#f3f3f3}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
       ".plots{display:flex;flex-wrap:wrap;gap:12px}.note{color:#555;font-size:90%}\n</style>\n</head>\n<body>\n";
  h += fmt::format(
      "<h1>edgep4 evaluate pose</h1>\n<p class=\"note\">edgep4 {}, binding '{}' of {}, table {}: {}x{} array, pitch "
      "{:g} x {:g} mm, thresholds: contact {}, grip_ok {}. Contact model: tool {:g} mm wide, cell radius {:g} mm, {:g} counts fully "
      "pressed. Sweep: tilt {}, offset {}, {} seeds.</p>\n",
      EDGEP4_VERSION, html_escape(sweep.binding), html_escape(sweep.tasks_source), html_escape(sweep.table_file),
      g.rows, g.columns, g.gap_x_mm, g.gap_y_mm, sweep.fsr_threshold, sweep.grip_ok_threshold, c.tool_width_mm, c.cell_radius_mm,
      c.pressed_counts, html_escape(describe_values(sweep.options.angles_deg, "deg")),
      html_escape(describe_values(sweep.options.offsets_mm, "mm")), sweep.options.seeds.size());

  h += "<h2>Summary</h2>\n<table>\n";
  auto row = [&h](const std::string& what, const std::string& value) { h += "<tr>" + cell(what) + num(value) + "</tr>\n"; };
  row(fmt::format("corrected, |tilt| ≥ {:g} deg", kDetectionFromDeg), format_share(s.detection_rate));
  if (s.band_worst) {
    row(fmt::format("corrected, {:g} ≤ |tilt| ≤ {:g} deg", kBandFromDeg, kBandToDeg),
        format_share(s.band_detection_rate));
    row("worst tilt in that band", fmt::format("{:g} deg: {}", s.band_worst->angle_deg,
                                               format_share(s.band_worst->share(PoseOutcome::correct))));
  }
  row(fmt::format("grip_ok with |tilt| ≥ {:g} deg", kFalseGripOkFromDeg),
      fmt::format("{} of {} frames", s.false_grip_ok_frames, s.tilted_frames));
  if (s.residual_deg.count)
    row("residual tilt, median / worst", fmt::format("{:.1f} / {:.1f} deg", s.residual_deg.median, s.residual_deg.worst));
  if (s.translation_mm.count)
    row("translation error, median / worst",
        fmt::format("{:.1f} / {:.1f} mm", s.translation_mm.median, s.translation_mm.worst));
  row("blind tilts (under 50 % corrected)", describe_ranges(s.blind_ranges_deg));
  h += "</table>\n<div class=\"plots\">\n" + outcome_plot(s) + residual_plot(s) + detection_heatmap(sweep) + "</div>\n";

  h += "<h2>By tilt</h2>\n<table>\n<tr><th>tilt (deg)</th>";
  for (PoseOutcome o : kPoseOutcomes) h += "<th>" + std::string(pose_outcome_name(o)) + "</th>";
  h += "<th>residual p50 / max (deg)</th><th>translation p50 / max (mm)</th></tr>\n";
  for (const auto& r : s.by_angle) {
    h += "<tr>" + num(fmt::format("{:g}", r.angle_deg));
    for (PoseOutcome o : kPoseOutcomes) h += num(format_share(r.share(o)));
    if (r.residual_deg.count)
      h += num(fmt::format("{:.1f} / {:.1f}", r.residual_deg.median, r.residual_deg.worst)) +
           num(fmt::format("{:.1f} / {:.1f}", r.translation_mm.median, r.translation_mm.worst));
    else
      h += num("-") + num("-");
    h += "</tr>\n";
  }
  return h + "</table>\n</body>\n</html>\n";
}

}  // namespace edgep4
