// The time panels: speed, joint acceleration and joint jerk, each a min/max envelope per pixel
// column, so that no tick's extreme is lost at any program length.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "plot_panels.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

namespace {

constexpr double speed_height = 220, acceleration_height = 240, jerk_height = 200;  // [px]

// The envelope's columns, one per pixel of the plot area, and the time axis.
struct Columns {
  std::vector<Bucket> cols;
  svg::Axis t;
};

Columns columns(const PlotCollector& c, const svg::Box& b) {
  const std::vector<Bucket>& all = c.envelope().buckets();
  const double t_lo = all.empty() ? 0 : all.front().t0;
  const double t_hi = all.empty() ? 1 : std::max(all.back().t1, t_lo + 1e-3);
  const std::size_t n = static_cast<std::size_t>(b.w);
  return {c.envelope().columns(n, t_lo, t_hi), {t_lo, t_hi, b.x, b.x + b.w}};
}

// Appends "M x y0 V y1" for the column at x, at least one pixel tall.
void bar(std::string& d, double x, double y0, double y1) {
  if (y0 < y1) std::swap(y0, y1);
  if (y0 - y1 < 1) y0 += 0.5, y1 -= 0.5;
  fmt::format_to(std::back_inserter(d), "M{:.1f} {:.1f}V{:.1f}", x, y0, y1);
}

double x_of(const svg::Box& b, std::size_t i) {
  return b.x + static_cast<double>(i) + 0.5;
}

std::string peaks_attribute(const std::array<double, 3>& p) {
  return fmt::format("{} {} {}", p[0], p[1], p[2]);
}

}  // namespace

const char* joint_color(std::size_t joint) {
  static constexpr const char* table[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  return table[joint % 3];
}

double draw_speed_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                        double top) {
  const svg::Box b = svg::panel_box(top, speed_height);
  const Columns cs = columns(c, b);
  double v_hi = 1e-9;
  for (const Bucket& k : c.envelope().buckets()) v_hi = std::max({v_hi, k.v_max, k.requested});
  const bool limit_shown =
      ctx.speed_limit_is_tool && std::isfinite(ctx.speed_limit) && ctx.speed_limit <= 2 * v_hi;
  if (limit_shown) v_hi = std::max(v_hi, ctx.speed_limit);
  const svg::Axis v{0, 1.08 * v_hi, b.y + b.h, b.y};
  svg::frame(
      svg, b,
      "Path speed: planned (blue: min..max per pixel column), requested feed (orange dashes)",
      "t [s]", "v [mm/s]");
  svg::grid(svg, b, cs.t, true);
  svg::grid(svg, b, v, false);
  std::string band, req;
  for (std::size_t i = 0; i < cs.cols.size(); ++i) {
    const Bucket& k = cs.cols[i];
    if (k.t0 > k.t1) continue;
    bar(band, x_of(b, i), v(k.v_min), v(k.v_max));
    fmt::format_to(std::back_inserter(req), "{}{:.1f} {:.1f}",
                   req.empty() || k.gap_before ? "M" : " L", x_of(b, i), v(k.requested));
  }
  auto out = std::back_inserter(svg);
  fmt::format_to(out,
                 "<g id='speed-panel' data-peak-speed='{}' data-axis='{} {} {} {}'>\n"
                 "<path stroke='#1f5fbf' stroke-width='1' d='{}'/>\n"
                 "<path fill='none' stroke='#ff7f0e' stroke-width='1.2' stroke-dasharray='5 3' "
                 "d='{}'/>\n</g>\n",
                 c.peak_speed(), v.lo, v.hi, v.p_lo, v.p_hi, band, req);
  if (limit_shown) {
    svg::hline(svg, b, v(ctx.speed_limit), "#d00000", "8 5", 1.5);
    svg::text(svg, b.x + b.w - 4, v(ctx.speed_limit) - 4, 11,
              fmt::format("limit {:g} mm/s", ctx.speed_limit), "end", "#d00000");
  } else if (ctx.speed_limit_is_tool && std::isfinite(ctx.speed_limit)) {
    svg::text(svg, b.x + b.w - 4, b.y + 14, 11,
              fmt::format("limit {:g} mm/s (above the frame)", ctx.speed_limit), "end", "#d00000");
  }
  return b.y + b.h + 70;
}

double draw_acceleration_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                               double top) {
  const svg::Box b = svg::panel_box(top, acceleration_height);
  const Columns cs = columns(c, b);
  const std::array<double, 3>& peaks = c.peak_acceleration();
  const double peak = std::max({peaks[0], peaks[1], peaks[2]});
  const double limit = c.acceleration_limit();
  const bool has_limit = std::isfinite(limit) && limit > 0;
  const double clip = PlotCollector::clip_factor * limit;
  double a_hi = !has_limit     ? 1.05 * peak
                : peak <= clip ? std::max(1.05 * peak, 1.15 * limit)
                               : clip;
  if (!(a_hi > 0)) a_hi = 1;
  const svg::Axis a{-a_hi, a_hi, b.y + b.h, b.y};
  std::uint64_t over = 0;
  for (const Bucket& k : c.envelope().buckets()) over += k.a_over;
  std::string title = "Joint accelerations, " + ctx.joint_label;
  if (has_limit) title += fmt::format(" (red: limits \u00b1{:g} mm/s^2)", limit);
  svg::frame(svg, b, title, "t [s]", "qdd [mm/s^2]");
  svg::grid(svg, b, cs.t, true);
  svg::grid(svg, b, a, false);
  auto out = std::back_inserter(svg);
  fmt::format_to(out,
                 "<g id='acceleration-panel' data-peak-qdd='{}' data-over='{}' "
                 "data-axis='{} {} {} {}'>\n",
                 peaks_attribute(peaks), over, a.lo, a.hi, a.p_lo, a.p_hi);
  for (std::size_t j = 0; j < 3; ++j) {
    std::string d;
    for (std::size_t i = 0; i < cs.cols.size(); ++i) {
      const Bucket& k = cs.cols[i];
      if (k.t0 > k.t1) continue;
      bar(d, x_of(b, i), a(std::max(k.a_min[j], -a_hi)), a(std::min(k.a_max[j], a_hi)));
    }
    fmt::format_to(out, "<path stroke='{}' stroke-opacity='0.6' stroke-width='1' d='{}'/>\n",
                   joint_color(j), d);
  }
  // Where the curve leaves the frame: a mark at the edge with the ticks beyond it.
  for (std::size_t i = 0; i < cs.cols.size(); ++i) {
    const Bucket& k = cs.cols[i];
    if (k.t0 > k.t1 || k.a_over == 0) continue;
    const bool up = std::max({k.a_max[0], k.a_max[1], k.a_max[2]}) > a_hi;
    const double x = x_of(b, i), y = up ? b.y : b.y + b.h;
    fmt::format_to(
        out,
        "<path class='off-scale' d='M{:.1f} {:.1f}l4 {}h-8z' fill='#d00000'>"
        "<title>t = {:.3f}..{:.3f} s: {} ticks beyond \u00b1{:g} mm/s^2</title></path>\n",
        x, y, up ? 7 : -7, k.t0, k.t1, k.a_over, a_hi);
  }
  svg += "</g>\n";
  if (has_limit) {
    for (double l : {limit, -limit}) svg::hline(svg, b, a(l), "#d00000", "8 5", 1.5);
  }
  if (over > 0)
    svg::text(svg, b.x + 8, b.y + b.h + 48, 12,
              fmt::format("{} ticks beyond the frame (\u00b1{:g} mm/s^2 = {:g} x the limit), "
                          "marked by red triangles; peak {:.4g} mm/s^2",
                          over, a_hi, PlotCollector::clip_factor, peak),
              "start", "#c00000");
  const std::array<std::string, 3> names = joint_names(ctx.joint_label);
  for (std::size_t j = 0; j < 3; ++j) {
    const double x = b.x + b.w - 150 + 48 * static_cast<double>(j);
    fmt::format_to(out, "<line x1='{}' y1='{}' x2='{}' y2='{}' stroke='{}' stroke-width='3'/>\n", x,
                   b.y - 12, x + 18, b.y - 12, joint_color(j));
    svg::text(svg, x + 22, b.y - 8, 12, names[j]);
  }
  return b.y + b.h + (over > 0 ? 80 : 70);
}

double draw_jerk_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                       double top) {
  const svg::Box b = svg::panel_box(top, jerk_height);
  const Columns cs = columns(c, b);
  std::array<double, 3> peaks{};
  for (const Bucket& k : c.envelope().buckets())
    for (std::size_t j = 0; j < 3; ++j) peaks[j] = std::max(peaks[j], k.jerk[j]);
  const double peak = std::max({peaks[0], peaks[1], peaks[2], 10.0});
  const double d_hi = std::ceil(std::log10(peak)), d_lo = std::max(0.0, d_hi - 7);
  const svg::Axis y{d_lo, d_hi, b.y + b.h, b.y};
  const auto to_y = [&](double v) {
    return y(std::clamp(std::log10(std::max(v, 1e-300)), d_lo, d_hi));
  };
  svg::frame(svg, b,
             "Joint jerk, " + ctx.joint_label + ": |third difference of q| / Ts^3, max per pixel",
             "t [s]", "|jerk| [mm/s^3], log");
  svg::grid(svg, b, cs.t, true);
  auto out = std::back_inserter(svg);
  for (double e = d_lo; e <= d_hi; e += 1) {
    svg::hline(svg, b, y(e), "#e2e2e2", "none", 1);
    svg::text(svg, b.x - 4, y(e) + 3.5, 10, fmt::format("1e{:g}", e), "end", "#444");
  }
  fmt::format_to(out, "<g id='jerk-panel' data-peak-jerk='{}'>\n", peaks_attribute(peaks));
  for (std::size_t j = 0; j < 3; ++j) {
    std::string d;
    for (std::size_t i = 0; i < cs.cols.size(); ++i) {
      const Bucket& k = cs.cols[i];
      if (k.t0 > k.t1) continue;
      bar(d, x_of(b, i), b.y + b.h, to_y(k.jerk[j]));
    }
    fmt::format_to(out, "<path stroke='{}' stroke-opacity='0.5' stroke-width='1' d='{}'/>\n",
                   joint_color(j), d);
  }
  svg += "</g>\n";
  svg::text(svg, b.x + b.w - 4, b.y + 14, 11,
            fmt::format("peak {:.3g} mm/s^3", std::max({peaks[0], peaks[1], peaks[2]})), "end");
  return b.y + b.h + 70;
}

}  // namespace steadyfeed::cli
