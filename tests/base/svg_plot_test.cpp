// Inline SVG plots: what the analyze page draws, checked in the SVG text.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <regex>

#include "latency_histogram.h"
#include "svg_plot.h"

namespace edgep4 {
namespace {

struct Box {
  double left = 0, top = 0, right = 0, bottom = 0;
};

// The plot area: the one grey-framed rectangle every plot draws around its data.
Box plot_area(const std::string& svg) {
  std::smatch m;
  const std::regex frame(R"re(<rect x="([\d.]+)" y="([\d.]+)" width="([\d.]+)" height="([\d.]+)" fill="none" stroke="#888"/>)re");
  if (!std::regex_search(svg, m, frame)) return {};
  const double x = std::stod(m[1]), y = std::stod(m[2]);
  return {x, y, x + std::stod(m[3]), y + std::stod(m[4])};
}

// Where the text `label` is drawn.
std::pair<double, double> text_position(const std::string& svg, const std::string& label) {
  std::smatch m;
  const std::regex text("<text x=\"([\\d.]+)\" y=\"([\\d.]+)\"[^>]*>" + label + "</text>");
  if (!std::regex_search(svg, m, text)) return {-1, -1};
  return {std::stod(m[1]), std::stod(m[2])};
}

TEST(SvgPlot, LegendsSitOutsideThePlotArea) {
  // Two paths that fill the whole plot, as a trajectory before and after suppression does.
  SvgSeries before{"before suppression", "#bbbbbb", {}}, after{"after suppression", "#1f77b4", {}};
  for (int i = 0; i <= 100; ++i) {
    before.points.emplace_back(i, i % 2 ? 100 : 0);
    after.points.emplace_back(i, i % 2 ? 0 : 100);
  }
  std::vector<std::pair<std::string, std::vector<LogLinearHistogram::Bin>>> cdfs{
      {"feedback to correction", {{100, 101, 5}, {200, 201, 5}}}};
  for (const std::string& svg : {svg_lines({before, after}, {"trajectory", "x (mm)", "y (mm)", nullptr, nullptr, true}),
                                 svg_cdf(cdfs, {"CDF", "delay", "fraction", nullptr, nullptr, false}, {"#1f77b4"})}) {
    const Box area = plot_area(svg);
    ASSERT_GT(area.bottom, area.top) << svg;
    for (const char* label : {"before suppression", "after suppression", "feedback to correction"}) {
      if (svg.find(std::string(">") + label + "<") == std::string::npos) continue;
      const auto [x, y] = text_position(svg, label);
      ASSERT_GE(x, 0) << label << "\n" << svg;
      const bool inside = x >= area.left && x <= area.right && y >= area.top && y <= area.bottom;
      EXPECT_FALSE(inside) << label << " at " << x << "," << y << "\n" << svg;
    }
  }
}

std::size_t bars_of(const std::string& svg, const std::string& color) {
  std::size_t n = 0;
  const std::string mark = "fill=\"" + color + "\"><title>";
  for (auto p = svg.find(mark); p != std::string::npos; p = svg.find(mark, p + 1)) ++n;
  return n;
}

TEST(SvgPlot, OneOutlierDoesNotSquashTheHistogramIntoOneBar) {
  LogLinearHistogram h;
  for (std::uint64_t v = 120; v < 130; ++v)
    for (int i = 0; i < 100; ++i) h.record(v);  // 1 000 residences of 120 .. 129 ns
  h.record(1000000);                            // and one of 1 ms
  const auto ns = [](double v) { return fmt::format("{:g} ns", v); };
  const std::string svg = svg_histogram(h.nonempty_bins(), {"residence", "residence time", "frames", ns, nullptr, false},
                                        "#1f77b4");
  // p99 of 1 001 samples is rank 991, 129 ns: the bars cover 120 .. 129 ns, one a nanosecond.
  EXPECT_EQ(bars_of(svg, "#1f77b4"), 10u) << svg;
  EXPECT_NE(svg.find("1 sample above 129 ns not shown"), std::string::npos) << svg;

  LogLinearHistogram no_outlier;
  for (std::uint64_t v = 120; v < 130; ++v) no_outlier.record(v);
  const std::string whole = svg_histogram(no_outlier.nonempty_bins(), {"residence", "x", "frames", ns, nullptr, false},
                                          "#1f77b4");
  EXPECT_EQ(bars_of(whole, "#1f77b4"), 10u);
  EXPECT_EQ(whole.find("not shown"), std::string::npos);
}

}  // namespace
}  // namespace edgep4
