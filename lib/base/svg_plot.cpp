#include "svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace edgep4 {

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

constexpr double kWidth = 560, kHeight = 300;
constexpr double kLeft = 70, kRight = 16, kTop = 30, kBottom = 46;

// 1, 2 or 5 times a power of ten, so that about `target` ticks cover [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target = 6) {
  if (!(hi > lo)) hi = lo + 1;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

std::string default_format(double v) { return fmt::format("{:g}", v); }

struct Frame {
  double x0, x1, y0, y1;
  double px0 = kLeft, px1 = kWidth - kRight, py0 = kHeight - kBottom, py1 = kTop;
  double sx(double x) const { return px0 + (x - x0) / (x1 - x0) * (px1 - px0); }
  double sy(double y) const { return py0 + (y - y0) / (y1 - y0) * (py1 - py0); }
};

// Legends and notes go in rows below the axes, never over the data (a trajectory fills its
// whole plot area, and a CDF ends in the top right corner).
constexpr double kFooterRow = 15;

std::string open_svg(const SvgAxes& axes, std::size_t footer_rows = 0) {
  const double height = kHeight + kFooterRow * static_cast<double>(footer_rows);
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0} {1}\" width=\"{0}\" height=\"{1}\" role=\"img\" "
      "aria-label=\"{2}\">\n<rect width=\"{0}\" height=\"{1}\" fill=\"#fff\"/>\n"
      "<text x=\"{3}\" y=\"18\" font-size=\"14\" font-weight=\"bold\">{2}</text>\n",
      kWidth, height, html_escape(axes.title), kLeft);
}

// One footer row per entry: a colour swatch and its label, or (no colour) a note.
std::string footer(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::string s;
  double y = kHeight + 8;
  for (const auto& [label, color] : entries) {
    if (!color.empty())
      s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"12\" height=\"3\" fill=\"{}\"/>", kLeft, y - 4, color);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\"{}>{}</text>\n", color.empty() ? kLeft : kLeft + 18,
                     y, color.empty() ? " fill=\"#555\"" : "", html_escape(label));
    y += kFooterRow;
  }
  return s;
}

std::string draw_axes(const Frame& f, const SvgAxes& axes) {
  auto xf = axes.x_format ? axes.x_format : default_format;
  auto yf = axes.y_format ? axes.y_format : default_format;
  std::string s = fmt::format("<g font-size=\"11\" fill=\"#333\" stroke=\"none\">\n");
  for (double t : nice_ticks(f.x0, f.x1)) {
    const double x = f.sx(t);
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
                     "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4}</text>\n",
                     x, f.py0, f.py1, f.py0 + 15, html_escape(xf(t)));
  }
  for (double t : nice_ticks(f.y0, f.y1, 5)) {
    const double y = f.sy(t);
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/>"
                     "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
                     f.px0, y, f.px1, f.px0 - 5, y + 4, html_escape(yf(t)));
  }
  s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"#888\"/>\n",
                   f.px0, f.py1, f.px1 - f.px0, f.py0 - f.py1);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", (f.px0 + f.px1) / 2,
                   kHeight - 8, html_escape(axes.x_label));
  s += fmt::format("<text transform=\"translate(14 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                   (f.py0 + f.py1) / 2, html_escape(axes.y_label));
  return s + "</g>\n";
}

std::string empty_plot(const SvgAxes& axes) {
  return open_svg(axes) + fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"#888\">no data</text>\n</svg>\n",
                                      kWidth / 2, kHeight / 2);
}

}  // namespace

namespace {

// The x range a histogram shows: up to the bin holding the 99th percentile. A log axis would
// not help: a switch's residences sit within a few percent of one value, which a log axis
// still draws as one bar beside a distant outlier. Clipping keeps the bulk's shape readable;
// the clipped samples are counted in a note, and the CDF beside it shows the full range.
struct ShownBins {
  std::vector<LogLinearHistogram::Bin> bins;
  std::uint64_t hidden = 0;  // samples in bins above the last shown
};

ShownBins bins_up_to_p99(const std::vector<LogLinearHistogram::Bin>& bins) {
  std::uint64_t total = 0;
  for (const auto& b : bins) total += b.count;
  const std::uint64_t rank = nearest_rank(kP99, total);
  ShownBins shown;
  std::uint64_t seen = 0;
  for (const auto& b : bins) {
    if (seen >= rank) shown.hidden += b.count;
    else shown.bins.push_back(b);
    seen += b.count;
  }
  return shown;
}

}  // namespace

std::string svg_histogram(const std::vector<LogLinearHistogram::Bin>& all_bins, const SvgAxes& axes,
                          const std::string& color, unsigned bars) {
  if (all_bins.empty()) return empty_plot(axes);
  const ShownBins shown = bins_up_to_p99(all_bins);
  const auto& bins = shown.bins;
  const double lo = static_cast<double>(bins.front().lower);
  // Integer bar widths: samples are integers, so a fractional width would alias into stripes.
  const double span = static_cast<double>(bins.back().lower) + 1 - lo;
  const double width = std::max(1.0, std::ceil(span / bars));
  bars = static_cast<unsigned>(std::ceil(span / width));
  const double hi = lo + bars * width;
  std::vector<std::uint64_t> counts(bars, 0);
  for (const auto& b : bins) {
    auto i = static_cast<std::size_t>((static_cast<double>(b.lower) - lo) / width);
    counts[std::min<std::size_t>(i, bars - 1)] += b.count;
  }
  const double top = static_cast<double>(*std::max_element(counts.begin(), counts.end()));
  Frame f{lo, hi, 0, top * 1.05};
  std::vector<std::pair<std::string, std::string>> notes;
  if (shown.hidden > 0) {
    const auto xf = axes.x_format ? axes.x_format : default_format;
    notes.emplace_back(fmt::format("{} sample{} above {} not shown", shown.hidden, shown.hidden == 1 ? "" : "s",
                                   xf(static_cast<double>(bins.back().lower))),
                       "");
  }
  std::string s = open_svg(axes, notes.size()) + draw_axes(f, axes);
  for (unsigned i = 0; i < bars; ++i) {
    if (counts[i] == 0) continue;
    const double x0 = f.sx(lo + i * width), x1 = f.sx(lo + (i + 1) * width);
    const double y = f.sy(static_cast<double>(counts[i]));
    s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\"><title>{}</title></rect>\n",
                     x0, y, std::max(x1 - x0 - 1, 1.0), f.py0 - y, color, counts[i]);
  }
  return s + footer(notes) + "</svg>\n";
}

std::string svg_cdf(const std::vector<std::pair<std::string, std::vector<LogLinearHistogram::Bin>>>& series,
                    const SvgAxes& axes, const std::vector<std::string>& colors) {
  double lo = std::numeric_limits<double>::max(), hi = 0;
  for (const auto& [label, bins] : series) {
    if (bins.empty()) continue;
    lo = std::min(lo, static_cast<double>(bins.front().lower));
    hi = std::max(hi, static_cast<double>(bins.back().lower));
  }
  if (lo > hi) return empty_plot(axes);
  if (hi <= lo) hi = lo + 1;
  Frame f{lo, hi, 0, 1};
  std::string s = draw_axes(f, axes);
  std::vector<std::pair<std::string, std::string>> keys;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& [label, bins] = series[k];
    if (bins.empty()) continue;
    const std::string& color = colors[k % colors.size()];
    std::uint64_t total = 0;
    for (const auto& b : bins) total += b.count;
    std::string path = fmt::format("M{:.1f},{:.1f}", f.sx(static_cast<double>(bins.front().lower)), f.sy(0));
    std::uint64_t cum = 0;
    for (const auto& b : bins) {
      cum += b.count;
      const double x = f.sx(static_cast<double>(b.lower));
      path += fmt::format(" L{:.1f},{:.1f}", x, f.sy(static_cast<double>(cum) / static_cast<double>(total)));
    }
    path += fmt::format(" L{:.1f},{:.1f}", f.px1, f.sy(1));
    s += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>\n", path, color);
    keys.emplace_back(label, color);
  }
  return open_svg(axes, keys.size()) + s + footer(keys) + "</svg>\n";
}

std::string svg_lines(const std::vector<SvgSeries>& series, const SvgAxes& axes) {
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& sr : series)
    for (const auto& [x, y] : sr.points) {
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  if (x0 > x1) return empty_plot(axes);
  if (x1 - x0 < 1e-9) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
  Frame f{x0, x1, y0, y1};
  if (axes.equal_aspect) {
    // Widen the narrower range so one unit spans the same pixels on both axes.
    const double per_px = std::max((x1 - x0) / (f.px1 - f.px0), (y1 - y0) / (f.py0 - f.py1));
    const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
    f.x0 = cx - per_px * (f.px1 - f.px0) / 2, f.x1 = cx + per_px * (f.px1 - f.px0) / 2;
    f.y0 = cy - per_px * (f.py0 - f.py1) / 2, f.y1 = cy + per_px * (f.py0 - f.py1) / 2;
  }
  std::string s = draw_axes(f, axes);
  std::vector<std::pair<std::string, std::string>> keys;
  for (const auto& sr : series) {
    if (sr.points.empty()) continue;
    std::string pts;
    for (const auto& [x, y] : sr.points) pts += fmt::format("{:.1f},{:.1f} ", f.sx(x), f.sy(y));
    s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\" stroke-opacity=\"0.85\"/>\n",
                     pts, sr.color);
    keys.emplace_back(sr.label, sr.color);
  }
  return open_svg(axes, keys.size()) + s + footer(keys) + "</svg>\n";
}

namespace {

// Edges halfway between neighbouring centres, so unevenly spaced sweeps still tile.
std::vector<double> cell_edges(const std::vector<double>& centres) {
  std::vector<double> edges;
  const double lone = 0.5;
  if (centres.size() == 1) return {centres[0] - lone, centres[0] + lone};
  edges.push_back(centres[0] - (centres[1] - centres[0]) / 2);
  for (std::size_t i = 1; i < centres.size(); ++i) edges.push_back((centres[i - 1] + centres[i]) / 2);
  edges.push_back(centres.back() + (centres.back() - centres[centres.size() - 2]) / 2);
  return edges;
}

std::string mix_with_white(const std::string& color, double share) {
  unsigned r = 0, g = 0, b = 0;
  if (color.size() == 7 && std::sscanf(color.c_str(), "#%02x%02x%02x", &r, &g, &b) != 3) r = g = b = 0;
  auto channel = [share](unsigned c) {
    return static_cast<unsigned>(std::lround(255.0 + (static_cast<double>(c) - 255.0) * share));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", channel(r), channel(g), channel(b));
}

}  // namespace

std::string svg_heatmap(const SvgHeatMap& map, const SvgAxes& axes, const std::string& color,
                        const std::string& legend) {
  if (map.xs.empty() || map.ys.empty() || map.values.size() != map.xs.size() * map.ys.size())
    return empty_plot(axes);
  const std::vector<double> xe = cell_edges(map.xs), ye = cell_edges(map.ys);
  Frame f{xe.front(), xe.back(), ye.front(), ye.back()};
  std::string cells;
  for (std::size_t iy = 0; iy < map.ys.size(); ++iy)
    for (std::size_t ix = 0; ix < map.xs.size(); ++ix) {
      const double v = std::clamp(map.values[iy * map.xs.size() + ix], 0.0, 1.0);
      const double x0 = f.sx(xe[ix]), x1 = f.sx(xe[ix + 1]), y0 = f.sy(ye[iy + 1]), y1 = f.sy(ye[iy]);
      cells += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"{}\"><title>{:g}, {:g}: "
          "{:.0f} %</title></rect>\n",
          x0, y0, x1 - x0 + 0.3, y1 - y0 + 0.3, mix_with_white(color, v), map.xs[ix], map.ys[iy], v * 100);
    }
  // Cells first, then the grid and frame on top of them.
  return open_svg(axes, 1) + cells + draw_axes(f, axes) + footer({{legend, color}}) + "</svg>\n";
}

}  // namespace edgep4
