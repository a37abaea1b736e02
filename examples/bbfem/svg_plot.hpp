// A small log-log line plot written as SVG, for work-precision diagrams.
#pragma once

#include <string>
#include <vector>

namespace bbfem::cli {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // positive values; others are skipped
};

/// SVG text of a log-log plot of the series (markers joined by lines), with
/// decade grid lines, axis labels and a legend; `y_marks` are drawn as
/// labelled dashed horizontal lines (target values) where they fall inside
/// the plotted range.
std::string loglog_svg(const std::vector<PlotSeries>& series, const std::string& title,
                       const std::string& x_label, const std::string& y_label,
                       const std::vector<double>& y_marks = {});

}  // namespace bbfem::cli
