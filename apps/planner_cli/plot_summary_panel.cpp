// The summary panel: the share of the extruded length at each speed, and the report's totals.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>

#include "plot_panels.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

namespace {

constexpr double panel_height = 220;  // [px]
constexpr std::size_t bars = 20;      // histogram bars [count]

// Histogram of the extruded length by speed, in the left 55 % of the panel.
void histogram(std::string& svg, const PlotCollector& c, const svg::Box& b) {
  const auto& h = c.histogram().length;
  const double total = std::accumulate(h.begin(), h.end(), 0.0);
  const double v_top = std::max(1.05 * c.peak_extruding_speed(), 1.0);
  std::array<double, bars> share{};
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (h[k] == 0 || !(total > 0)) continue;
    const double v = (static_cast<double>(k) + 0.5) * SpeedHistogram::width;
    share[std::min(bars - 1, static_cast<std::size_t>(v / v_top * bars))] += h[k] / total;
  }
  const double s_max = std::max(1e-9, *std::max_element(share.begin(), share.end()));
  const svg::Axis x{0, v_top, b.x, b.x + b.w}, y{0, 1.1 * 100 * s_max, b.y + b.h, b.y};
  svg::grid(svg, b, x, true);
  svg::grid(svg, b, y, false);
  auto out = std::back_inserter(svg);
  fmt::format_to(out, "<g id='histogram' data-extruded-mm='{}'>\n", total);
  for (std::size_t k = 0; k < bars; ++k) {
    const double v0 = v_top * k / bars, v1 = v_top * (k + 1) / bars;
    const double top = y(100 * share[k]);
    fmt::format_to(out,
                   "<rect x='{:.1f}' y='{:.1f}' width='{:.1f}' height='{:.1f}' fill='{}'>"
                   "<title>{:.0f}-{:.0f} mm/s: {:.1f} % of the extruded length</title></rect>\n",
                   x(v0) + 1, top, x(v1) - x(v0) - 2, b.y + b.h - top,
                   svg::speed_color(svg::speed_step((v0 + v1) / 2, c.peak_extruding_speed())), v0,
                   v1, 100 * share[k]);
  }
  svg += "</g>\n";
}

void totals(std::string& svg, const PlotCollector& c, const PlotContext& ctx, double x, double y) {
  const PlotTotals& t = ctx.totals;
  const double peak_a =
      std::max({c.peak_acceleration()[0], c.peak_acceleration()[1], c.peak_acceleration()[2]});
  const std::string lines[] = {
      "Whole program (as in --report):",
      fmt::format("print time {:.1f} s ({:.0f} min), {} runs", t.duration, t.duration / 60, t.runs),
      fmt::format("extruded {:.2f} m, {:.1f} % of it at the requested feed",
                  t.extrusion_length / 1000, 100 * t.at_feed_share),
      fmt::format("speed dips {}, ticks above a limit {}", t.dips, t.limit_ticks),
      fmt::format("max speed ripple {:.3g}", t.max_ripple),
      fmt::format("max corner deviation {:.4g} mm", t.max_deviation),
      "Shown:",
      fmt::format("{} ticks, {} above the acceleration limit", c.ticks(), c.over_limit()),
      fmt::format("peak speed {:.4g} mm/s, peak |qdd| {:.4g} mm/s^2", c.peak_speed(), peak_a),
      fmt::format("layers in the print: {}", c.layers()),
  };
  for (const std::string& line : lines) {
    const bool head = line.back() == ':';
    fmt::format_to(std::back_inserter(svg), "<text x='{}' y='{}' font-size='12'{}>{}</text>\n", x,
                   y, head ? " font-weight='bold'" : "", svg::escape(line));
    y += head ? 18 : 16;
  }
}

}  // namespace

double draw_summary_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                          double top) {
  svg::Box b = svg::panel_box(top, panel_height);
  b.w *= 0.5;
  svg::frame(svg, b, "Share of the extruded length at each speed (shown part)",
             "planned speed [mm/s]", "% of length");
  histogram(svg, c, b);
  totals(svg, c, ctx, b.x + b.w + 30, top + 10);
  return b.y + b.h + 60;
}

}  // namespace steadyfeed::cli
