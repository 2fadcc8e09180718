// The path panel: the extruded path coloured by speed, framed on what is extruded.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "plot_panels.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

namespace {

// Data [mm] to pixels with equal scales, the extruded box centred.
struct PathFrame {
  svg::Axis x, y;
  double scale;  // [px/mm]
};

PathFrame fit(const PlotCollector& c, const svg::Box& b) {
  const bool extruded = c.extruded_lo().x() <= c.extruded_hi().x();
  Eigen::Vector2d lo = extruded ? c.extruded_lo() : c.all_lo();
  Eigen::Vector2d hi = extruded ? c.extruded_hi() : c.all_hi();
  if (c.ticks() == 0) lo = {0, 0}, hi = {1, 1};
  const Eigen::Vector2d pad = 0.03 * (hi - lo) + Eigen::Vector2d::Constant(0.5);
  lo -= pad, hi += pad;
  const double scale = std::min(b.w / (hi.x() - lo.x()), b.h / (hi.y() - lo.y()));
  const Eigen::Vector2d mid = (lo + hi) / 2;
  const double hw = b.w / scale / 2, hh = b.h / scale / 2;
  return {{mid.x() - hw, mid.x() + hw, b.x, b.x + b.w},
          {mid.y() - hh, mid.y() + hh, b.y + b.h, b.y},
          scale};
}

// The trace again at the output tolerance: no detail finer than a third of a pixel.
std::vector<TracePoint> output_points(const PlotCollector& c, double scale) {
  const std::vector<TracePoint>& in = c.trace().points();
  const double tol = PlotCollector::output_tolerance / scale;
  if (tol <= c.trace().tolerance()) return in;
  Trace t(in.size() + 1, tol);
  const double step = std::max(1.0, 0.05 * c.peak_speed());
  for (const TracePoint& p : in) t.add(p, step);
  t.finish();
  return t.points();
}

constexpr int travel_style = svg::colors;   // after the speed steps
constexpr std::size_t chunk_points = 4000;  // points per group of paths [count]

// Appends the paths of one style group, travel first, then the speed steps; clears them.
void flush(std::string& svg, std::vector<std::string>& d) {
  auto out = std::back_inserter(svg);
  for (int style = travel_style; style >= 0; --style) {
    std::string& s = d[static_cast<std::size_t>(style)];
    if (s.empty()) continue;
    const bool tr = style == travel_style;
    fmt::format_to(out, "<path class='{}' stroke='{}' stroke-width='{}' d='{}'/>\n",
                   tr ? "travel" : "extrusion", tr ? "#b0b0b0" : svg::speed_color(style),
                   tr ? 5 : 11, s);
    s.clear();
  }
}

// One <path> per style, in tenths of a pixel; in chunks of the print order, so that later
// layers are drawn over earlier ones.
void draw_trace(std::string& svg, const std::vector<TracePoint>& pts, const PathFrame& f,
                double v_max) {
  std::vector<std::string> d(svg::colors + 1);
  std::vector<std::size_t> last(svg::colors + 1, static_cast<std::size_t>(-1));
  const auto px = [&](const TracePoint& p) {
    return std::make_pair(std::lround(10 * f.x(p.x)), std::lround(10 * f.y(p.y)));
  };
  svg += "<g transform='scale(0.1)' fill='none' stroke-linejoin='round' stroke-linecap='round'>\n";
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (i % chunk_points == 0) {
      flush(svg, d);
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
  flush(svg, d);
  svg += "</g>\n";
}

void draw_marks(std::string& svg, const PlotCollector& c, const PathFrame& f) {
  auto out = std::back_inserter(svg);
  svg += "<g class='marks'>\n";
  for (const PlotMark& m : c.marks()) {
    const double x = f.x(m.x), y = f.y(m.y);
    if (m.limit)
      fmt::format_to(out,
                     "<path class='limit' d='M{:.1f} {:.1f}l4 7h-8z' fill='#d00000'><title>{}"
                     "</title></path>\n",
                     x, y - 4, svg::escape(m.text));
    else
      fmt::format_to(out,
                     "<circle class='dip' cx='{:.1f}' cy='{:.1f}' r='3' fill='none' "
                     "stroke='#e8000b' stroke-width='1'><title>{}</title></circle>\n",
                     x, y, svg::escape(m.text));
  }
  svg += "</g>\n";
}

void draw_legend(std::string& svg, double y, double v_max) {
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
  fmt::format_to(out, "<circle cx='{}' cy='{}' r='3.5' fill='none' stroke='#e8000b'/>\n", x + 62,
                 y + 7);
  svg::text(svg, x + 69, y + 11, 10, "dip");
  fmt::format_to(out, "<path d='M{} {}l4 7h-8z' fill='#d00000'/>\n", x + 100, y + 3);
  svg::text(svg, x + 107, y + 11, 10, "limit");
}

}  // namespace

double draw_path_panel(std::string& svg, const PlotCollector& c, double top) {
  const svg::Box b = svg::panel_box(top, PlotCollector::path_height);
  const PathFrame f = fit(c, b);
  const bool xz = c.selection().view == PlotView::xz;
  svg::frame(svg, b,
             fmt::format("{} path, coloured by planned speed (hover a mark for its G-code line)",
                         xz ? "XZ" : "XY"),
             "x [mm]", xz ? "z [mm]" : "y [mm]");
  fmt::format_to(std::back_inserter(svg),
                 "<g id='path-panel' data-frame='{} {} {} {}' data-extruded='{} {} {} {}' "
                 "data-z='{} {}'>\n"
                 "<clipPath id='path-clip'><rect x='{}' y='{}' width='{}' height='{}'/>"
                 "</clipPath>\n",
                 f.x.lo, f.x.hi, f.y.lo, f.y.hi, c.extruded_lo().x(), c.extruded_hi().x(),
                 c.extruded_lo().y(), c.extruded_hi().y(), c.extruded_z_lo(), c.extruded_z_hi(),
                 b.x, b.y, b.w, b.h);
  svg::grid(svg, b, f.x, true);
  svg::grid(svg, b, f.y, false);
  svg += "<g clip-path='url(#path-clip)'>\n";
  const double v_max = c.peak_extruding_speed();
  draw_trace(svg, output_points(c, f.scale), f, v_max);
  draw_marks(svg, c, f);
  svg += "</g>\n</g>\n";
  draw_legend(svg, b.y + b.h + 40, v_max);
  return b.y + b.h + 95;
}

}  // namespace steadyfeed::cli
