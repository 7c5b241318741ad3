#include "tools/doe/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace doe::cli {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

std::string TickLabel(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step))));
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

// A "nice" tick step (1, 2 or 5 x 10^k) giving about `count` ticks over span.
double NiceStep(double span, int count) {
  if (!(span > 0)) return 1;
  const double raw = span / count, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  return (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10) * mag;
}

}  // namespace

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string SvgLinePlot(const std::string& title, const std::string& x_label, const std::string& y_label,
                        const std::vector<Series>& series, bool equal_axes, int width, int height) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double pad_y = 0.05 * (y1 - y0), pad_x = equal_axes ? 0.05 * (x1 - x0) : 0.0;
  y0 -= pad_y, y1 += pad_y, x0 -= pad_x, x1 += pad_x;
  const double left = 70, right = 150, top = 30, bottom = 45;
  const double pw = width - left - right, ph = height - top - bottom;
  if (equal_axes) {  // same metres per pixel on both axes
    const double sx = (x1 - x0) / pw, sy = (y1 - y0) / ph, s = std::max(sx, sy);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    x0 = cx - 0.5 * s * pw, x1 = cx + 0.5 * s * pw, y0 = cy - 0.5 * s * ph, y1 = cy + 0.5 * s * ph;
  }
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return top + ph - (y - y0) / (y1 - y0) * ph; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<title>" << XmlEscape(title) << "</title>\n";
  o << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" << XmlEscape(title) << "</text>\n";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#888\"/>\n";
  const double xs = NiceStep(x1 - x0, 6), ys = NiceStep(y1 - y0, 5);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-12; t += xs)
    o << "<line x1=\"" << Num(px(t)) << "\" y1=\"" << top + ph << "\" x2=\"" << Num(px(t)) << "\" y2=\"" << top
      << "\" stroke=\"#eee\"/><text x=\"" << Num(px(t)) << "\" y=\"" << top + ph + 14
      << "\" text-anchor=\"middle\">" << TickLabel(t, xs) << "</text>\n";
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-12; t += ys)
    o << "<line x1=\"" << left << "\" y1=\"" << Num(py(t)) << "\" x2=\"" << left + pw << "\" y2=\"" << Num(py(t))
      << "\" stroke=\"#eee\"/><text x=\"" << left - 5 << "\" y=\"" << Num(py(t) + 4) << "\" text-anchor=\"end\">"
      << TickLabel(t, ys) << "</text>\n";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 8 << "\" text-anchor=\"middle\">" << XmlEscape(x_label)
    << "</text>\n";
  o << "<text transform=\"translate(14," << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << XmlEscape(y_label) << "</text>\n";
  int row = 0;
  for (const Series& s : series) {
    o << "<polyline class=\"series\" data-label=\"" << XmlEscape(s.label) << "\" fill=\"none\" stroke=\"" << s.colour
      << "\" stroke-width=\"1.5\"" << (s.dashed ? " stroke-dasharray=\"5,3\"" : "") << " points=\"";
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) o << Num(px(s.x[i])) << "," << Num(py(s.y[i])) << " ";
    o << "\"/>\n";
    const double ly = top + 10 + 16 * row++;
    o << "<line x1=\"" << left + pw + 10 << "\" y1=\"" << ly << "\" x2=\"" << left + pw + 30 << "\" y2=\"" << ly
      << "\" stroke=\"" << s.colour << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"5,3\"" : "")
      << "/><text x=\"" << left + pw + 35 << "\" y=\"" << ly + 4 << "\">" << XmlEscape(s.label) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::string SvgBarChart(const std::string& title, const std::vector<std::string>& groups,
                        const std::vector<std::string>& metrics, const std::vector<std::string>& colours,
                        const std::vector<std::vector<double>>& values, double y_max, int width, int height) {
  const double left = 50, right = 130, top = 30, bottom = 40;
  const double pw = width - left - right, ph = height - top - bottom;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<title>" << XmlEscape(title) << "</title>\n";
  o << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" << XmlEscape(title) << "</text>\n";
  const double ys = NiceStep(y_max, 5);
  for (double t = 0; t <= y_max + 1e-12; t += ys) {
    const double y = top + ph - t / y_max * ph;
    o << "<line x1=\"" << left << "\" y1=\"" << Num(y) << "\" x2=\"" << left + pw << "\" y2=\"" << Num(y)
      << "\" stroke=\"#eee\"/><text x=\"" << left - 5 << "\" y=\"" << Num(y + 4) << "\" text-anchor=\"end\">"
      << TickLabel(t, ys) << "</text>\n";
  }
  const double group_w = pw / std::max<size_t>(1, groups.size());
  const double bar_w = 0.8 * group_w / std::max<size_t>(1, metrics.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    const double gx = left + g * group_w + 0.1 * group_w;
    for (size_t m = 0; m < metrics.size(); ++m) {
      const double v = g < values.size() && m < values[g].size() ? values[g][m] : NAN;
      if (!std::isfinite(v)) continue;
      const double h = std::clamp(v / y_max, 0.0, 1.0) * ph;
      o << "<rect class=\"bar\" data-group=\"" << XmlEscape(groups[g]) << "\" data-metric=\"" << XmlEscape(metrics[m])
        << "\" data-value=\"" << v << "\" x=\"" << Num(gx + m * bar_w) << "\" y=\"" << Num(top + ph - h)
        << "\" width=\"" << Num(bar_w * 0.9) << "\" height=\"" << Num(h) << "\" fill=\"" << colours[m % colours.size()]
        << "\"/>\n";
    }
    o << "<text x=\"" << Num(gx + 0.4 * group_w) << "\" y=\"" << top + ph + 15 << "\" text-anchor=\"middle\">"
      << XmlEscape(groups[g]) << "</text>\n";
  }
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#888\"/>\n";
  for (size_t m = 0; m < metrics.size(); ++m)
    o << "<rect x=\"" << left + pw + 10 << "\" y=\"" << top + 4 + 16 * m << "\" width=\"12\" height=\"10\" fill=\""
      << colours[m % colours.size()] << "\"/><text x=\"" << left + pw + 27 << "\" y=\"" << top + 13 + 16 * m << "\">"
      << XmlEscape(metrics[m]) << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace doe::cli
