// SPDX-License-Identifier: AGPL-3.0-or-later
// The surgeon's report as one self-contained HTML page: tables of the numbers, the pictures as
// data: URIs and the plots as inline SVG drawn here (no charting library: the CLI is Qt-free and
// the plots are simple polylines).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "report_metrics.h"

namespace tetdrill::cli {

/// One line of a plot.
struct PlotSeries {
  std::string name;
  std::string colour;  ///< "#rrggbb"
  std::vector<double> y;
};

/// A horizontal reference line (a margin, a threshold).
struct PlotLine {
  double y = 0.0;
  std::string label;
  std::string colour;
};

/// An SVG line plot (640 x 260 px) of `series` over `x`; y limited to [yMin, yMax] (values outside
/// are drawn at the edge). Long series are thinned to at most 1500 points, keeping each bucket's
/// minimum and maximum. Non-finite values are left out.
std::string svgPlot(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                    const std::vector<double>& x, const std::vector<PlotSeries>& series,
                    const std::vector<PlotLine>& lines, double yMin, double yMax);

/// A rendered picture (PNG bytes) and its caption.
struct ReportPicture {
  std::string caption;
  std::string png;
};

/// What the page says about its input.
struct ReportContext {
  std::string input;      ///< the file given
  std::string inputKind;  ///< "recording" or "session"
  std::string source;     ///< gui, drill, simulate (or "gui session")
  std::string mesh;
  std::vector<std::string> notes;  ///< what is unavailable and how numbers were computed
};

/// Base64 (RFC 4648, with padding).
std::string base64(const std::string& bytes);

/// Escapes &, <, >, " for HTML text and attributes.
std::string htmlEscape(const std::string& text);

/// The distance, force and removed-volume plots of a report (empty strings where unavailable).
struct ReportPlots {
  std::string distance, force, removed;
};
ReportPlots reportPlots(const ReportMetrics& m);

/// The whole page.
std::string reportHtml(const ReportContext& ctx, const ReportMetrics& m,
                       const std::vector<ReportPicture>& pictures, const ReportPlots& plots);

}  // namespace tetdrill::cli
