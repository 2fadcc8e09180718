// The per-layer grid (--plot-view layers): one small XY panel per layer shown, all at one scale
// and framed on the extrusion of every layer but the first (a purge line would set the frame),
// coloured by planned speed.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "plot_panels.hpp"
#include "plot_path_draw.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

namespace {

constexpr int columns = 3;              // panels per row [count]
constexpr double gap = 14, label = 16;  // between panels, above each for its label [px]
constexpr double min_aspect = 0.4, max_aspect = 1.0;  // panel height / width [-]
constexpr double stroke = 0.8;                        // extrusion line width [px]

// A round length near a quarter of `span` [mm]: 1, 2 or 5 times a power of ten.
double scale_bar_length(double span) {
  const double raw = span / 4, p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= raw) return m * p;
  return p;
}

void draw_layer(std::string& svg, const GalleryLayer& l, const svg::Box& cell, const PathFrame& f,
                double v_max, double peak_speed) {
  auto out = std::back_inserter(svg);
  fmt::format_to(out,
                 "<g class='layer-panel' id='layer-{0}' data-layer='{0}' data-z='{1} {2}' "
                 "data-extruded='{3} {4} {5} {6}' data-frame='{7} {8} {9} {10}' "
                 "data-box='{11} {12} {13} {14}'>\n",
                 l.index, l.z_lo, l.z_hi, l.lo.x(), l.hi.x(), l.lo.y(), l.hi.y(), f.x.lo, f.x.hi,
                 f.y.lo, f.y.hi, cell.x, cell.y, cell.w, cell.h);
  const std::string z =
      l.z_hi - l.z_lo > 1e-6 ? fmt::format("{:g}..{:g}", l.z_lo, l.z_hi) : fmt::format("{:g}", l.z);
  const bool clipped = l.lo.x() <= l.hi.x() && (l.lo.x() < f.x.lo || l.hi.x() > f.x.hi ||
                                                l.lo.y() < f.y.lo || l.hi.y() > f.y.hi);
  svg::text(svg, cell.x, cell.y - 4, 11,
            fmt::format("layer {}, z = {} mm{}", l.index, z, clipped ? " (clipped)" : ""));
  fmt::format_to(out,
                 "<clipPath id='layer-clip-{0}'><rect x='{1}' y='{2}' width='{3}' height='{4}'/>"
                 "</clipPath>\n<rect x='{1}' y='{2}' width='{3}' height='{4}' fill='#fbfbfb' "
                 "stroke='#444'/>\n<g clip-path='url(#layer-clip-{0})'>\n",
                 l.index, cell.x, cell.y, cell.w, cell.h);
  draw_trace(svg, output_points(l.trace, f.scale, peak_speed), f, v_max, stroke);
  svg += "</g>\n</g>\n";
}

// Above the grid: what is shown, and a scale bar valid for every panel.
void draw_heading(std::string& svg, const PlotCollector& c, double x, double y, double scale,
                  double span) {
  const LayerGallery& g = c.gallery();
  const std::size_t shown = g.layers().size();
  const std::string which =
      g.stride() == 1 ? fmt::format("{} layers", shown)
                      : fmt::format("{} of {} layers: the multiples of {}, layer 1 and the last",
                                    shown, c.layers(), g.stride());
  fmt::format_to(std::back_inserter(svg),
                 "<text x='{}' y='{}' font-size='15' font-weight='bold'>{}</text>\n", x, y - 26,
                 svg::escape("XY per layer, coloured by planned speed; " + which));
  const double len = scale_bar_length(span), px = len * scale;
  fmt::format_to(std::back_inserter(svg),
                 "<path d='M{0} {1}v-5M{0} {1}h{2}v-5' stroke='#222' fill='none'/>\n", x, y - 8,
                 px);
  svg::text(svg, x + px + 6, y - 8, 11,
            fmt::format("{:g} mm (the same scale in every panel; travels in grey)", len));
}

}  // namespace

double draw_layers_panel(std::string& svg, const PlotCollector& c, double top) {
  const LayerGallery& g = c.gallery();
  const std::vector<GalleryLayer>& layers = g.layers();
  const bool upper = g.upper_lo().x() <= g.upper_hi().x();
  const bool extruded = c.extruded_lo().x() <= c.extruded_hi().x();
  Eigen::Vector2d lo = upper ? g.upper_lo() : extruded ? c.extruded_lo() : c.all_lo();
  Eigen::Vector2d hi = upper ? g.upper_hi() : extruded ? c.extruded_hi() : c.all_hi();
  if (c.ticks() == 0) lo = {0, 0}, hi = {1, 1};
  const double w = (svg::width - 2 * svg::margin - (columns - 1) * gap) / columns;
  const Eigen::Vector2d span = (hi - lo) * 1.06 + Eigen::Vector2d::Constant(1.0);
  const double h = w * std::clamp(span.y() / span.x(), min_aspect, max_aspect);
  const double y0 = top + 30;
  const PathFrame first = fit_path_frame(lo, hi, {svg::margin, y0 + label, w, h});
  draw_heading(svg, c, svg::margin, y0, first.scale, first.x.hi - first.x.lo);
  const double v_max = c.peak_extruding_speed();
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const int col = static_cast<int>(k % columns), row = static_cast<int>(k / columns);
    const svg::Box cell{svg::margin + col * (w + gap), y0 + label + row * (h + label + gap), w, h};
    draw_layer(svg, layers[k], cell, fit_path_frame(lo, hi, cell), v_max, c.peak_speed());
  }
  const std::size_t rows = (std::max<std::size_t>(layers.size(), 1) + columns - 1) / columns;
  const double bottom = y0 + static_cast<double>(rows) * (h + label + gap);
  if (layers.empty())
    svg::text(svg, svg::margin, y0 + label + 20, 12, "no extrusion in the part shown");
  draw_speed_legend(svg, bottom + 4, v_max, false);
  return bottom + 60;
}

}  // namespace steadyfeed::cli
