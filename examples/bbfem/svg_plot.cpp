#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace bbfem::cli {

namespace {
std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}
}  // namespace

std::string loglog_svg(const std::vector<PlotSeries>& series, const std::string& title, const std::string& x_label,
                       const std::string& y_label, const std::vector<double>& y_marks) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0 && std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        x0 = std::min(x0, std::log10(s.x[i]));
        x1 = std::max(x1, std::log10(s.x[i]));
        y0 = std::min(y0, std::log10(s.y[i]));
        y1 = std::max(y1, std::log10(s.y[i]));
      }
  if (!(x0 <= x1)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  x0 = std::floor(x0), x1 = std::max(x0 + 1, std::ceil(x1));
  y0 = std::floor(y0), y1 = std::max(y0 + 1, std::ceil(y1));
  // The legend's width follows its longest label (about 7 px per character at 12 px).
  std::size_t longest = 0;
  for (const PlotSeries& s : series) longest = std::max(longest, s.label.size());
  const double right = std::max(200.0, 60.0 + 7.0 * static_cast<double>(longest));
  const double left = 80, top = 40, bottom = 60, W = 520 + right, H = 480;
  const double pw = W - left - right, ph = H - top - bottom;
  auto px = [&](double v) { return left + (std::log10(v) - x0) / (x1 - x0) * pw; };
  auto py = [&](double v) { return top + (y1 - std::log10(v)) / (y1 - y0) * ph; };
  // Ten distinct colours; every second series is dashed, so that two
  // variants of one method stay apart in print.
  static const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  constexpr std::size_t kColours = sizeof colours / sizeof colours[0];

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << W / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">" << escape(title)
    << "</text>\n";
  for (double d = x0; d <= x1 + 1e-9; d += 1) {
    const double x = left + (d - x0) / (x1 - x0) * pw;
    o << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << top + ph
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << x << "\" y=\"" << top + ph + 18 << "\" text-anchor=\"middle\">1e"
      << static_cast<int>(d) << "</text>\n";
  }
  for (double d = y0; d <= y1 + 1e-9; d += 1) {
    const double y = top + (y1 - d) / (y1 - y0) * ph;
    o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << left - 8 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">1e"
      << static_cast<int>(d) << "</text>\n";
  }
  for (double m : y_marks) {
    if (!(m > 0) || std::log10(m) < y0 || std::log10(m) > y1) continue;
    char label[32];
    std::snprintf(label, sizeof label, "%g", m);
    o << "<line x1=\"" << left << "\" y1=\"" << py(m) << "\" x2=\"" << left + pw << "\" y2=\"" << py(m)
      << "\" stroke=\"#888\" stroke-dasharray=\"2,4\"/>\n<text x=\"" << left + 4 << "\" y=\"" << py(m) - 3
      << "\" fill=\"#666\" font-size=\"10\">target " << label << "</text>\n";
  }
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 16 << "\" text-anchor=\"middle\">" << escape(x_label)
    << "</text>\n<text transform=\"translate(20," << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escape(y_label) << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    const char* c = colours[k % kColours];
    std::ostringstream points;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0 && std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        points << px(s.x[i]) << "," << py(s.y[i]) << " ";
        o << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(s.y[i]) << "\" r=\"3.5\" fill=\"" << c << "\"/>\n";
      }
    const char* dash = k % 2 ? " stroke-dasharray=\"6,3\"" : "";
    o << "<polyline points=\"" << points.str() << "\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.5\""
      << dash << "/>\n";
    const double ly = top + 16 + 20 * k;
    o << "<line x1=\"" << left + pw + 14 << "\" y1=\"" << ly << "\" x2=\"" << left + pw + 38 << "\" y2=\"" << ly
      << "\" stroke=\"" << c << "\" stroke-width=\"2\"" << dash << "/>\n<text x=\"" << left + pw + 44 << "\" y=\"" << ly + 4
      << "\">" << escape(s.label) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace bbfem::cli
