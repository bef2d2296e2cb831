// SPDX-License-Identifier: AGPL-3.0-or-later
#include "report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace tetdrill::cli {

namespace {

constexpr double kW = 640, kH = 260, kLeft = 62, kRight = 14, kTop = 28, kBottom = 40;
constexpr std::size_t kMaxPoints = 1500;

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double niceStep(double range) {
  if (!(range > 0)) return 1.0;
  const double raw = range / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / mag;
  return (n < 1.5 ? 1.0 : n < 3.0 ? 2.0 : n < 7.0 ? 5.0 : 10.0) * mag;
}

/// Indices to draw: all when short, else per bucket the first, minimum and maximum.
std::vector<std::size_t> thin(const std::vector<double>& y) {
  std::vector<std::size_t> keep;
  if (y.size() <= kMaxPoints) {
    for (std::size_t i = 0; i < y.size(); ++i) keep.push_back(i);
    return keep;
  }
  const std::size_t buckets = kMaxPoints / 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * y.size() / buckets;
    const std::size_t hi = std::max(lo + 1, (b + 1) * y.size() / buckets);
    std::size_t mn = lo, mx = lo;
    for (std::size_t i = lo; i < hi; ++i) {
      if (y[i] < y[mn]) mn = i;
      if (y[i] > y[mx]) mx = i;
    }
    keep.push_back(std::min(mn, mx));
    if (mn != mx) keep.push_back(std::max(mn, mx));
  }
  return keep;
}

std::string rgbHex(const std::array<std::uint8_t, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

}  // namespace

std::string htmlEscape(const std::string& t) {
  std::string o;
  for (const char c : t) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 |
                       static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += k[v >> 6 & 63];
    out += k[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < in.size() ? k[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string svgPlot(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                    const std::vector<double>& x, const std::vector<PlotSeries>& series,
                    const std::vector<PlotLine>& lines, double yMin, double yMax) {
  double x0 = x.empty() ? 0.0 : x.front();
  double x1 = x.empty() ? 1.0 : x.back();
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!(yMax > yMin)) yMax = yMin + 1.0;
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  auto px = [&](double v) { return kLeft + (v - x0) / (x1 - x0) * pw; };
  auto py = [&](double v) {
    return kTop + (1.0 - (std::clamp(v, yMin, yMax) - yMin) / (yMax - yMin)) * ph;
  };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kW << "\" height=\"" << kH
    << "\" viewBox=\"0 0 " << kW << " " << kH << "\" font-family=\"sans-serif\" font-size=\"11\">"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
    << "<text x=\"" << kW / 2 << "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\">"
    << htmlEscape(title) << "</text>";
  // Grid and ticks.
  const double ys = niceStep(yMax - yMin);
  for (double v = std::ceil(yMin / ys) * ys; v <= yMax + 1e-9 * ys; v += ys) {
    s << "<line x1=\"" << kLeft << "\" x2=\"" << kW - kRight << "\" y1=\"" << py(v) << "\" y2=\""
      << py(v) << "\" stroke=\"#ddd\"/><text x=\"" << kLeft - 4 << "\" y=\"" << py(v) + 4
      << "\" text-anchor=\"end\">" << fmt(v) << "</text>";
  }
  const double xs = niceStep(x1 - x0);
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9 * xs; v += xs) {
    s << "<line y1=\"" << kTop << "\" y2=\"" << kH - kBottom << "\" x1=\"" << px(v) << "\" x2=\""
      << px(v) << "\" stroke=\"#eee\"/><text x=\"" << px(v) << "\" y=\"" << kH - kBottom + 14
      << "\" text-anchor=\"middle\">" << fmt(v) << "</text>";
  }
  s << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#444\"/>";
  s << "<text x=\"" << kLeft + pw / 2 << "\" y=\"" << kH - 6 << "\" text-anchor=\"middle\">"
    << htmlEscape(xLabel) << "</text><text transform=\"translate(14," << kTop + ph / 2
    << ") rotate(-90)\" text-anchor=\"middle\">" << htmlEscape(yLabel) << "</text>";
  for (const PlotLine& l : lines) {
    if (l.y < yMin || l.y > yMax) continue;
    s << "<line x1=\"" << kLeft << "\" x2=\"" << kW - kRight << "\" y1=\"" << py(l.y) << "\" y2=\""
      << py(l.y) << "\" stroke=\"" << l.colour << "\" stroke-dasharray=\"5,3\"/><text x=\""
      << kW - kRight - 4 << "\" y=\"" << py(l.y) - 3 << "\" text-anchor=\"end\" fill=\"" << l.colour
      << "\">" << htmlEscape(l.label) << "</text>";
  }
  double legendY = kTop + 14;
  for (const PlotSeries& ser : series) {
    s << "<polyline fill=\"none\" stroke-width=\"1.5\" stroke=\"" << ser.colour << "\" points=\"";
    for (const std::size_t i : thin(ser.y)) {
      if (i >= x.size() || !std::isfinite(ser.y[i])) continue;
      s << fixed(px(x[i]), 1) << "," << fixed(py(ser.y[i]), 1) << " ";
    }
    // Legend: a swatch in the series' colour, the name in dark text (light colours stay legible).
    s << "\"/><line x1=\"" << kLeft + 8 << "\" x2=\"" << kLeft + 26 << "\" y1=\"" << legendY - 4
      << "\" y2=\"" << legendY - 4 << "\" stroke-width=\"3\" stroke=\"" << ser.colour
      << "\"/><text x=\"" << kLeft + 30 << "\" y=\"" << legendY << "\" fill=\"#222\">"
      << htmlEscape(ser.name) << "</text>";
    legendY += 13;
  }
  s << "</svg>";
  return s.str();
}

ReportPlots reportPlots(const ReportMetrics& m) {
  ReportPlots p;
  if (m.steps == 0) return p;
  const std::string xl = m.available.times ? "time (s)" : "step (no times in a session file)";
  if (!m.structures.empty()) {
    std::vector<PlotSeries> ser;
    std::vector<PlotLine> lines;
    double lo = 0.0, maxMargin = 0.0, hi = 0.0;
    for (const StructureReport& s : m.structures) {
      ser.push_back({s.name, rgbHex(s.rgb), s.distanceMm});
      for (const double d : s.distanceMm) {
        if (std::isfinite(d)) lo = std::min(lo, d), hi = std::max(hi, d);
      }
      maxMargin = std::max(maxMargin, s.marginMm);
      // One dashed line per distinct margin (structures usually share the default).
      const auto same = std::find_if(lines.begin(), lines.end(),
                                     [&](const PlotLine& l) { return l.y == s.marginMm; });
      if (same == lines.end()) {
        lines.push_back({s.marginMm, "margin " + fmt(s.marginMm) + " mm: " + s.name, "#806000"});
      } else {
        same->label += ", " + s.name;
      }
    }
    lines.push_back({0.0, "touching", "#c00000"});
    p.distance = svgPlot("Distance from the burr surface to each structure", xl, "distance (mm)",
                         m.timesS, ser, lines, lo, std::min(hi, std::max(10.0 * maxMargin, 5.0)));
  }
  if (m.available.forces) {
    const double hi = std::max({m.maxForceN, m.excessiveForceN * 1.1, 0.1});
    p.force = svgPlot(
        "Force commanded to the device", xl, "|F| (N)", m.timesS, {{"|F|", "#1f5fbf", m.forceN}},
        {{m.excessiveForceN, "excessive > " + fmt(m.excessiveForceN) + " N", "#c06000"}}, 0.0, hi);
  }
  if (m.available.stepVolumes) {
    p.removed = svgPlot("Removed volume", xl, "removed (mm³)", m.timesS,
                        {{"cumulative", "#555555", m.removedCumulativeMm3}}, {}, 0.0,
                        std::max(m.removedCumulativeMm3.back(), 1e-3));
  }
  return p;
}

std::string reportHtml(const ReportContext& c, const ReportMetrics& m,
                       const std::vector<ReportPicture>& pictures, const ReportPlots& plots) {
  std::ostringstream h;
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << htmlEscape(k) << "</th><td>" << v << "</td></tr>\n";
  };
  const std::string na = "<i>not available</i>";
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<title>TetDrill report</title><style>"
    << "body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
    << "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
    << "th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}th{background:#f3f3f3}"
    << "td.n{text-align:right}figure{display:inline-block;margin:0 1em 1em 0}"
    << "img{border:1px solid #ccc;max-width:480px}.note{color:#555;font-size:90%}"
    << "</style></head><body>\n<h1>TetDrill drilling report</h1>\n";
  h << "<table>\n";
  row("input", htmlEscape(c.input) + " (" + htmlEscape(c.inputKind) + ")");
  row("source", htmlEscape(c.source));
  row("mesh", htmlEscape(c.mesh));
  row("steps", std::to_string(m.steps));
  row("duration", m.available.times ? fixed(m.durationS, 3) + " s" : na);
  row("path length", fixed(m.pathLengthMm, 2) + " mm" +
                         (m.available.times ? "" : " (capsules that cut the bone only)"));
  row("removed volume",
      fixed(m.removedMm3, 3) + " mm³ of " + fixed(m.initialVolumeMm3, 1) + " mm³");
  row("max force", m.available.forces ? fixed(m.maxForceN, 3) + " N" : na);
  row("mean force", m.available.forces ? fixed(m.meanForceN, 3) + " N (time-weighted)" : na);
  row("time with excessive force",
      m.available.forces && m.available.times
          ? fixed(m.excessiveForceTimeS, 3) + " s above " + fmt(m.excessiveForceN) + " N"
          : na);
  h << "</table>\n<h2>Removed volume per bone label</h2>\n<table><tr><th>label</th>"
    << "<th>initial (mm³)</th><th>removed (mm³)</th></tr>\n";
  for (const LabelVolume& l : m.byLabel) {
    h << "<tr><td>" << l.label << (l.label == 0 ? " (bone by HU, no label)" : "")
      << "</td><td class=n>" << fixed(l.initialMm3, 2) << "</td><td class=n>"
      << fixed(l.removedMm3, 3) << "</td></tr>\n";
  }
  h << "</table>\n<h2>Structures at risk</h2>\n";
  if (m.structures.empty()) {
    h << "<p>No structures (give --structures, or record with them).</p>\n";
  } else {
    h << "<table><tr><th>structure</th><th>margin (mm)</th><th>closest approach (mm)</th>"
      << "<th>at</th><th>burr centre (mm, LPS)</th><th>time inside margin (s)</th>"
      << "<th>drilled within margin (mm³)</th></tr>\n";
    for (const StructureReport& s : m.structures) {
      const auto& b = s.closestBurrCentre;
      h << "<tr><td><span style=\"color:" << rgbHex(s.rgb) << "\">&#9632;</span> "
        << htmlEscape(s.name) << "</td><td class=n>" << fmt(s.marginMm) << "</td><td class=n>"
        << (s.measured ? fixed(s.closestMm, 2) : na) << "</td><td>"
        << (m.available.times ? fixed(s.closestTimeS, 3) + " s"
                              : "step " + std::to_string(s.closestStep))
        << "</td><td>" << fixed(b[0], 1) << ", " << fixed(b[1], 1) << ", " << fixed(b[2], 1)
        << "</td><td class=n>" << (m.available.times ? fixed(s.timeInsideMarginS, 3) : na)
        << "</td><td class=n>" << fixed(s.removedWithinMarginMm3, 3) << "</td></tr>\n";
    }
    h << "</table>\n<h3>Warning events</h3>\n<table><tr><th>step</th><th>time (s)</th>"
      << "<th>structure</th><th>level</th><th>distance (mm)</th></tr>\n";
    const std::size_t shown = std::min<std::size_t>(m.events.size(), 200);
    for (std::size_t i = 0; i < shown; ++i) {
      const core::RecordedEvent& e = m.events[i];
      h << "<tr><td>" << e.step << "</td><td>"
        << (m.available.times && e.step < m.timesS.size() ? fixed(m.timesS[e.step], 3) : na)
        << "</td><td>" << htmlEscape(e.structure) << "</td><td>"
        << core::warningLevelName(e.previous) << " &rarr; " << core::warningLevelName(e.level)
        << "</td><td class=n>" << fixed(e.distanceMm, 2) << "</td></tr>\n";
    }
    h << "</table>\n";
    if (shown < m.events.size()) {
      h << "<p class=note>" << m.events.size() - shown << " more events in the JSON.</p>\n";
    }
  }
  h << "<h2>Pictures</h2>\n";
  for (const ReportPicture& p : pictures) {
    h << "<figure><img alt=\"" << htmlEscape(p.caption) << "\" src=\"data:image/png;base64,"
      << base64(p.png) << "\"><figcaption>" << htmlEscape(p.caption) << "</figcaption></figure>\n";
  }
  if (pictures.empty()) h << "<p>No pictures (--no-pictures).</p>\n";
  h << "<h2>Plots</h2>\n";
  for (const std::string* s : {&plots.distance, &plots.force, &plots.removed}) {
    if (!s->empty()) h << "<div>" << *s << "</div>\n";
  }
  h << "<h2>Notes</h2>\n<ul class=note>\n";
  for (const std::string& n : c.notes) h << "<li>" << htmlEscape(n) << "</li>\n";
  h << "</ul>\n</body></html>\n";
  return h.str();
}

}  // namespace tetdrill::cli
