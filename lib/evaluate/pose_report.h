#pragma once
// Views of one evaluate pose sweep: aligned text (the default), JSON (schema
// edgep4.evaluate-pose/2, docs/evaluate.md), CSV (one row per angle and offset) and one
// self-contained HTML page with SVG plots.
#include <string>

#include <nlohmann/json.hpp>

#include "pose_sweep.h"
#include "pose_sweep_summary.h"

namespace edgep4 {

std::string render_pose_sweep_text(const PoseSweep& sweep, const PoseSweepSummary& summary);
nlohmann::ordered_json pose_sweep_to_json(const PoseSweep& sweep, const PoseSweepSummary& summary);
std::string pose_sweep_to_csv(const PoseSweep& sweep);
std::string render_pose_sweep_html(const PoseSweep& sweep, const PoseSweepSummary& summary);

// "-85 .. 85 deg step 1 (171)", or the values when they are not evenly spaced.
std::string describe_values(const std::vector<double>& values, const std::string& unit);
// "35.2 %" for a share of 0.352: every view prints shares alike.
std::string format_share(double share);
// "-25 .. -15, 15 .. 25 deg", or "none".
std::string describe_ranges(const std::vector<std::pair<double, double>>& ranges);

}  // namespace edgep4
