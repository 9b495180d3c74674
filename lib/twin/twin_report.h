#pragma once
// The twin's summary, one data model (TwinResult) in three views: aligned text (stdout),
// JSON (summary.json, schema "edgep4.twin/1", docs/twin.md) and one self-contained HTML
// timeline page.
#include <string>

#include <nlohmann/json.hpp>

#include "topology.h"
#include "twin_run.h"

namespace edgep4 {

// Network-link commands of the edge run against the run without tremor suppression.
struct SuppressionFigures {
  std::uint64_t with_frames = 0, with_bytes = 0, without_frames = 0, without_bytes = 0;
  double reduction_percent() const;  // of frames
};
SuppressionFigures suppression_figures(const TwinResult& result);

// "tilted 30 deg, 2 mm", "straight", ...: how every view names a grip.
std::string grip_text(const GripPose& grip);
// A time after an event ("1.234 ms"), or "-" where it never came.
std::string time_after_text(const std::optional<std::uint64_t>& ns);

std::string render_twin_text(const Topology& topology, const TwinResult& result);
nlohmann::json twin_to_json(const Topology& topology, const TwinResult& result);
std::string render_twin_html(const Topology& topology, const TwinResult& result);

}  // namespace edgep4
