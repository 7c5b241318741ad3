// Small SVG charts for the self-contained HTML report: line plots with axes, ticks and a legend, and
// grouped bar charts. Written here rather than pulled in, because the report must open without
// network access or a Python stack; the output is plain SVG text.
#pragma once

#include <string>
#include <vector>

namespace doe::cli {

struct Series {
  std::string label, colour;
  std::vector<double> x, y;
  bool dashed = false;
};

// A line plot. equal_axes keeps metres square (trajectory top views).
std::string SvgLinePlot(const std::string& title, const std::string& x_label, const std::string& y_label,
                        const std::vector<Series>& series, bool equal_axes = false, int width = 640, int height = 400);

// Grouped bars: groups along x (e.g. variants), one bar per metric in each group, values in [0, y_max].
std::string SvgBarChart(const std::string& title, const std::vector<std::string>& groups,
                        const std::vector<std::string>& metrics, const std::vector<std::string>& colours,
                        const std::vector<std::vector<double>>& values,  // [group][metric]; NaN = no bar
                        double y_max, int width = 640, int height = 360);

// Escapes &, <, >, " for HTML/SVG text.
std::string XmlEscape(const std::string& text);

}  // namespace doe::cli
