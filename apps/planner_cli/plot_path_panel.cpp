// The path panel: the extruded path coloured by speed, framed on what is extruded.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "plot_panels.hpp"
#include "plot_path_draw.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

namespace {

// The frame on the extruded box (on every tick's when nothing is extruded).
PathFrame fit(const PlotCollector& c, const svg::Box& b) {
  const bool extruded = c.extruded_lo().x() <= c.extruded_hi().x();
  Eigen::Vector2d lo = extruded ? c.extruded_lo() : c.all_lo();
  Eigen::Vector2d hi = extruded ? c.extruded_hi() : c.all_hi();
  if (c.ticks() == 0) lo = {0, 0}, hi = {1, 1};
  return fit_path_frame(lo, hi, b);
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
  draw_trace(svg, output_points(c.trace(), f.scale, c.peak_speed()), f, v_max, 1.1);
  draw_marks(svg, c, f);
  svg += "</g>\n</g>\n";
  draw_speed_legend(svg, b.y + b.h + 40, v_max, true);
  return b.y + b.h + 95;
}

}  // namespace steadyfeed::cli
