#pragma once
// Small inline-SVG plots for the analyze HTML page: no scripts, no external resources.
// Legends and notes sit in rows below the axes, outside the plot area.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "latency_histogram.h"

namespace edgep4 {

struct SvgSeries {
  std::string label;
  std::string color;  // CSS colour
  std::vector<std::pair<double, double>> points;
};

struct SvgAxes {
  std::string title;
  std::string x_label, y_label;
  std::function<std::string(double)> x_format;  // tick labels; default: %g
  std::function<std::string(double)> y_format;
  bool equal_aspect = false;  // x-y trajectories: one mm is as long on both axes
};

// Bars from histogram bins, re-binned into at most `bars` equal-width bars from the minimum
// to the 99th percentile; samples above it are counted in a note below the plot.
std::string svg_histogram(const std::vector<LogLinearHistogram::Bin>& bins, const SvgAxes& axes,
                          const std::string& color, unsigned bars = 40);
// Empirical CDF as step lines, one series per distribution (bins from the same histogram type).
std::string svg_cdf(const std::vector<std::pair<std::string, std::vector<LogLinearHistogram::Bin>>>& series,
                    const SvgAxes& axes, const std::vector<std::string>& colors);
// Polylines (x-y paths).
std::string svg_lines(const std::vector<SvgSeries>& series, const SvgAxes& axes);

// A grid of shares in [0, 1] over two swept parameters, white (0) to `color` (1); each cell
// carries its value as a tooltip. values[iy * xs.size() + ix]; xs and ys ascending centres.
struct SvgHeatMap {
  std::vector<double> xs, ys;
  std::vector<double> values;
};
std::string svg_heatmap(const SvgHeatMap& map, const SvgAxes& axes, const std::string& color,
                        const std::string& legend);

std::string html_escape(const std::string& s);

}  // namespace edgep4
