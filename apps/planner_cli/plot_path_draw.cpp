#include "plot_path_draw.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "plot_collector.hpp"

namespace steadyfeed::cli {

PathFrame fit_path_frame(Eigen::Vector2d lo, Eigen::Vector2d hi, const svg::Box& b) {
  const Eigen::Vector2d pad = 0.03 * (hi - lo) + Eigen::Vector2d::Constant(0.5);
  lo -= pad, hi += pad;
  const double scale = std::min(b.w / (hi.x() - lo.x()), b.h / (hi.y() - lo.y()));
  const Eigen::Vector2d mid = (lo + hi) / 2;
  const double hw = b.w / scale / 2, hh = b.h / scale / 2;
  return {{mid.x() - hw, mid.x() + hw, b.x, b.x + b.w},
          {mid.y() - hh, mid.y() + hh, b.y + b.h, b.y},
          scale};
}

std::vector<TracePoint> output_points(const Trace& trace, double scale, double peak_speed) {
  const std::vector<TracePoint>& in = trace.points();
  const double tol = PlotCollector::output_tolerance / scale;
  if (tol <= trace.tolerance()) return in;
  Trace t(in.size() + 1, tol);
  const double step = std::max(1.0, 0.05 * peak_speed);
  for (const TracePoint& p : in) t.add(p, step);
  t.finish();
  return t.points();
}

namespace {

constexpr int travel_style = svg::colors;   // after the speed steps
constexpr std::size_t chunk_points = 4000;  // points per group of paths [count]

// Appends the paths of one style group, travel first, then the speed steps; clears them.
void flush(std::string& svg, std::vector<std::string>& d, double width) {
  auto out = std::back_inserter(svg);
  for (int style = travel_style; style >= 0; --style) {
    std::string& s = d[static_cast<std::size_t>(style)];
    if (s.empty()) continue;
    const bool tr = style == travel_style;
    fmt::format_to(out, "<path class='{}' stroke='{}' stroke-width='{:.0f}' d='{}'/>\n",
                   tr ? "travel" : "extrusion", tr ? "#b0b0b0" : svg::speed_color(style),
                   std::max(1.0, (tr ? 4.5 : 10) * width), s);
    s.clear();
  }
}

}  // namespace

// One <path> per style, in tenths of a pixel; in chunks of the print order, so that later
// layers are drawn over earlier ones.
void draw_trace(std::string& svg, const std::vector<TracePoint>& pts, const PathFrame& f,
                double v_max, double width) {
  std::vector<std::string> d(svg::colors + 1);
  std::vector<std::size_t> last(svg::colors + 1, static_cast<std::size_t>(-1));
  const auto px = [&](const TracePoint& p) {
    return std::make_pair(std::lround(10 * f.x(p.x)), std::lround(10 * f.y(p.y)));
  };
  svg += "<g transform='scale(0.1)' fill='none' stroke-linejoin='round' stroke-linecap='round'>\n";
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (i % chunk_points == 0) {
      flush(svg, d, width);
      std::fill(last.begin(), last.end(), static_cast<std::size_t>(-1));
    }
    if (pts[i].starts) continue;
    const int style = pts[i].extruding ? svg::speed_step(pts[i].speed, v_max) : travel_style;
    std::string& s = d[static_cast<std::size_t>(style)];
    auto out = std::back_inserter(s);
    if (last[static_cast<std::size_t>(style)] != i - 1) {
      const auto [x, y] = px(pts[i - 1]);
      fmt::format_to(out, "M{} {}", x, y);
    }
    const auto [x, y] = px(pts[i]);
    fmt::format_to(out, " {} {}", x, y);
    last[static_cast<std::size_t>(style)] = i;
  }
  flush(svg, d, width);
  svg += "</g>\n";
}

void draw_speed_legend(std::string& svg, double y, double v_max, bool marks) {
  auto out = std::back_inserter(svg);
  svg::text(svg, svg::margin, y + 11, 11, "extrusion speed [mm/s]:");
  for (int k = 0; k < svg::colors; ++k) {
    const double x = svg::margin + 130 + 62 * k;
    fmt::format_to(out, "<rect x='{}' y='{}' width='14' height='10' fill='{}'/>\n", x, y + 2,
                   svg::speed_color(k));
    svg::text(svg, x + 17, y + 11, 10,
              fmt::format("{:.3g}-{:.3g}", v_max * k / svg::colors, v_max * (k + 1) / svg::colors));
  }
  const double x = svg::margin + 130 + 62 * svg::colors;
  fmt::format_to(out,
                 "<line x1='{0}' y1='{1}' x2='{2}' y2='{1}' stroke='#b0b0b0' stroke-width='2'/>\n",
                 x, y + 7, x + 14);
  svg::text(svg, x + 17, y + 11, 10, "travel");
  if (!marks) return;
  fmt::format_to(out, "<circle cx='{}' cy='{}' r='3.5' fill='none' stroke='#e8000b'/>\n", x + 62,
                 y + 7);
  svg::text(svg, x + 69, y + 11, 10, "dip");
  fmt::format_to(out, "<path d='M{} {}l4 7h-8z' fill='#d00000'/>\n", x + 100, y + 3);
  svg::text(svg, x + 107, y + 11, 10, "limit");
}

}  // namespace steadyfeed::cli
