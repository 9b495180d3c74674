#include <fmt/format.h>

#include <algorithm>

#include <cmath>

#include "pose_report.h"

namespace edgep4 {

std::string describe_values(const std::vector<double>& values, const std::string& unit) {
  if (values.empty()) return "none";
  if (values.size() == 1) return fmt::format("{:g} {}", values[0], unit);
  const double step = values[1] - values[0];
  bool even = true;
  for (std::size_t i = 1; i < values.size(); ++i)
    if (std::fabs(values[i] - values[i - 1] - step) > 1e-9) even = false;
  if (even)
    return fmt::format("{:g} .. {:g} {} step {:g} ({})", values.front(), values.back(), unit, step, values.size());
  std::string s;
  for (double v : values) s += fmt::format("{}{:g}", s.empty() ? "" : ", ", v);
  return s + " " + unit;
}

std::string describe_ranges(const std::vector<std::pair<double, double>>& ranges) {
  if (ranges.empty()) return "none";
  std::string s;
  for (const auto& [from, to] : ranges) {
    if (!s.empty()) s += ", ";
    s += from == to ? fmt::format("{:g}", from) : fmt::format("{:g} .. {:g}", from, to);
  }
  return s + " deg";
}

std::string format_share(double share) { return fmt::format("{:.1f} %", share * 100); }

std::string render_pose_sweep_text(const PoseSweep& sweep, const PoseSweepSummary& s) {
  const Geometry& g = sweep.geometry;
  const GripTraceOptions& c = sweep.options.contact;
  std::uint64_t closed = 0;
  for (const auto& row : s.by_angle) closed += row.closed_frames();
  std::string out;
  auto w = std::back_inserter(out);
  fmt::format_to(w, "Binding '{}' of {}: {}x{} array, pitch {:g} x {:g} mm, thresholds: contact {}, grip_ok {}\n",
                 sweep.binding, sweep.tasks_source, g.rows, g.columns, g.gap_x_mm, g.gap_y_mm, sweep.fsr_threshold,
                 sweep.grip_ok_threshold);
  fmt::format_to(w, "Contact: tool {:g} mm wide, cell radius {:g} mm, {:g} counts fully pressed\n", c.tool_width_mm,
                 c.cell_radius_mm, c.pressed_counts);
  fmt::format_to(w, "Sweep: tilt {}, offset {}, {} seeds: {} closed-gripper frames\n\n",
                 describe_values(sweep.options.angles_deg, "deg"), describe_values(sweep.options.offsets_mm, "mm"),
                 sweep.options.seeds.size(), closed);
  // Each outcome's column is as wide as its name (at least a percentage's width).
  const auto column_width = [](PoseOutcome o) { return std::max<std::size_t>(7, pose_outcome_name(o).size()); };
  fmt::format_to(w, "{:>9}", "tilt deg");
  for (PoseOutcome o : kPoseOutcomes) fmt::format_to(w, "  {:>{}}", pose_outcome_name(o), column_width(o));
  fmt::format_to(w, "  {:>20}  {:>17}\n", "residual p50/max deg", "transl p50/max mm");
  for (const auto& row : s.by_angle) {
    fmt::format_to(w, "{:>9g}", row.angle_deg);
    for (PoseOutcome o : kPoseOutcomes) fmt::format_to(w, "  {:>{}}", format_share(row.share(o)), column_width(o));
    if (row.residual_deg.count)
      fmt::format_to(w, "  {:>20}  {:>17}\n",
                     fmt::format("{:.1f} / {:.1f}", row.residual_deg.median, row.residual_deg.worst),
                     fmt::format("{:.1f} / {:.1f}", row.translation_mm.median, row.translation_mm.worst));
    else
      fmt::format_to(w, "  {:>20}  {:>17}\n", "-", "-");
  }
  fmt::format_to(w, "\nCorrected, |tilt| >= {:g} deg: {}\n", kDetectionFromDeg, format_share(s.detection_rate));
  if (s.band_worst)
    fmt::format_to(w, "Corrected, {:g} <= |tilt| <= {:g} deg: {} (worst tilt {:g} deg: {})\n", kBandFromDeg,
                   kBandToDeg, format_share(s.band_detection_rate), s.band_worst->angle_deg,
                   format_share(s.band_worst->share(PoseOutcome::correct)));
  fmt::format_to(w, "Reported grip_ok with |tilt| >= {:g} deg: {} of {} frames\n", kFalseGripOkFromDeg,
                 s.false_grip_ok_frames, s.tilted_frames);
  if (s.residual_deg.count)
    fmt::format_to(w, "Residual tilt of corrections: median {:.1f} deg, worst {:.1f} deg\n", s.residual_deg.median,
                   s.residual_deg.worst);
  if (s.translation_mm.count)
    fmt::format_to(w, "Translation error of corrections: median {:.1f} mm, worst {:.1f} mm\n",
                   s.translation_mm.median, s.translation_mm.worst);
  fmt::format_to(w, "Blind tilts (under {:g} % corrected): {}\n", kBlindBelowShare * 100,
                 describe_ranges(s.blind_ranges_deg));
  return out;
}

}  // namespace edgep4
