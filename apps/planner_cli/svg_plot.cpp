#include "svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "steadyfeed/io/setpoint_writer.hpp"

namespace steadyfeed::cli {

namespace {

constexpr double width = 1000, margin = 70;
constexpr const char* joint_colors[3] = {"#d62728", "#2ca02c", "#1f77b4"};

// A linear map from data range [lo, hi] to pixels [p_lo, p_hi].
struct Axis {
  double lo, hi, p_lo, p_hi;
  double operator()(double v) const {
    return hi > lo ? p_lo + (v - lo) / (hi - lo) * (p_hi - p_lo) : (p_lo + p_hi) / 2;
  }
};

void frame(std::string& svg, double top, double height, const std::string& title,
           const std::string& x_label, const std::string& y_label, const Axis& x, const Axis& y) {
  auto out = std::back_inserter(svg);
  fmt::format_to(out, "<rect x='{}' y='{}' width='{}' height='{}' fill='#fafafa' stroke='#333'/>\n",
                 margin, top, width - 2 * margin, height);
  fmt::format_to(out, "<text x='{}' y='{}' font-size='16' font-weight='bold'>{}</text>\n", margin,
                 top - 10, title);
  fmt::format_to(out, "<text x='{}' y='{}' font-size='12' text-anchor='middle'>{}</text>\n",
                 width / 2, top + height + 32, x_label);
  fmt::format_to(out,
                 "<text x='{}' y='{}' font-size='12' text-anchor='middle' "
                 "transform='rotate(-90 {} {})'>{}</text>\n",
                 18, top + height / 2, 18, top + height / 2, y_label);
  // Range labels at the ends of each axis.
  fmt::format_to(out, "<text x='{}' y='{}' font-size='11'>{:.4g}</text>\n", margin,
                 top + height + 15, x.lo);
  fmt::format_to(out, "<text x='{}' y='{}' font-size='11' text-anchor='end'>{:.4g}</text>\n",
                 width - margin, top + height + 15, x.hi);
  fmt::format_to(out, "<text x='{}' y='{}' font-size='11' text-anchor='end'>{:.4g}</text>\n",
                 margin - 4, top + height, y.lo);
  fmt::format_to(out, "<text x='{}' y='{}' font-size='11' text-anchor='end'>{:.4g}</text>\n",
                 margin - 4, top + 10, y.hi);
}

void polyline(std::string& svg, const std::vector<std::pair<double, double>>& pts,
              const char* color, double stroke, const char* extra = "") {
  if (pts.size() < 2) return;
  auto out = std::back_inserter(svg);
  fmt::format_to(out, "<polyline fill='none' stroke='{}' stroke-width='{}' {} points='", color,
                 stroke, extra);
  for (const auto& p : pts) fmt::format_to(out, "{:.2f},{:.2f} ", p.first, p.second);
  svg += "'/>\n";
}

// Joint names from a label such as "towers A/B/C": the slash-separated names of its last word,
// "1", "2", "3" when there are not three of them.
std::array<std::string, 3> joint_names(const std::string& label) {
  const std::size_t space = label.find_last_of(' ');
  const std::string last = space == std::string::npos ? label : label.substr(space + 1);
  std::array<std::string, 3> out;
  std::size_t from = 0, k = 0;
  for (; k < 3; ++k) {
    const std::size_t slash = last.find('/', from);
    out[k] = last.substr(from, slash == std::string::npos ? std::string::npos : slash - from);
    if (out[k].empty()) break;
    if (slash == std::string::npos) {
      ++k;
      break;
    }
    from = slash + 1;
  }
  if (k != 3 || last.find('/', from) != std::string::npos) out = {"1", "2", "3"};
  return out;
}

}  // namespace

PlotCollector::PlotCollector(std::size_t capacity)
    : capacity_(std::max<std::size_t>(capacity, 16)) {
  xy_.reserve(xy_capacity() + 1);
  buckets_.reserve(capacity_ + 1);
}

void PlotCollector::thin_xy() {
  while (xy_.size() > xy_capacity() * 3 / 4) {
    xy_spacing_ = xy_spacing_ > 0 ? 2 * xy_spacing_ : 0.01;
    std::vector<XyPoint> kept;
    kept.reserve(xy_.size());
    for (const XyPoint& p : xy_) {
      if (kept.empty() || p.extruding != kept.back().extruding ||
          std::hypot(p.x - kept.back().x, p.y - kept.back().y) >= xy_spacing_)
        kept.push_back(p);
    }
    // Flag changes alone may exceed the capacity: then keep every other point.
    if (kept.size() == xy_.size()) {
      std::vector<XyPoint> half;
      for (std::size_t i = 0; i < kept.size(); i += 2) half.push_back(kept[i]);
      kept.swap(half);
    }
    xy_.swap(kept);
  }
}

void PlotCollector::merge_buckets() {
  std::size_t j = 0;
  for (std::size_t i = 0; i < buckets_.size(); i += 2, ++j) {
    Bucket b = buckets_[i];
    if (i + 1 < buckets_.size()) {
      const Bucket& c = buckets_[i + 1];
      b.t1 = c.t1;
      b.v_min = std::min(b.v_min, c.v_min);
      b.v_max = std::max(b.v_max, c.v_max);
      b.requested = std::max(b.requested, c.requested);
      b.cruise_peak = std::max(b.cruise_peak, c.cruise_peak);
      for (int k = 0; k < 3; ++k) {
        b.a_min[k] = std::min(b.a_min[k], c.a_min[k]);
        b.a_max[k] = std::max(b.a_max[k], c.a_max[k]);
      }
    }
    buckets_[j] = b;
  }
  buckets_.resize(j);
  stride_ *= 2;
}

void PlotCollector::add(const TickRecord& r) {
  // The run kind, not e increments: point lists and demos are extrusion runs with e = 0.
  const bool extruding = r.kind == RunKind::extrusion;
  // Points at rest (run ends, exact stops) are taken as they come; thinning treats them as any.
  const bool rest = r.speed == 0;
  if (xy_.empty() || extruding != xy_.back().extruding || rest ||
      std::hypot(r.position.x() - xy_.back().x, r.position.y() - xy_.back().y) >= xy_spacing_) {
    xy_.push_back({r.position.x(), r.position.y(), extruding, rest});
    if (xy_.size() > xy_capacity()) thin_xy();
  }
  // A cruise tick keeps the speed of the tick before; ramps change it every tick.
  const bool cruise =
      r.speed > 0 && std::fabs(r.speed - prev_speed_) <= 1e-9 * std::max(r.speed, 1.0);
  prev_speed_ = r.speed;
  const double qdd = cruise ? r.joint_acceleration.cwiseAbs().maxCoeff() : 0.0;
  if (in_bucket_ == 0) {
    if (buckets_.size() >= capacity_) merge_buckets();
    Bucket b;
    b.t0 = b.t1 = r.t;
    b.v_min = b.v_max = r.speed;
    b.requested = r.requested_speed;
    for (int k = 0; k < 3; ++k) b.a_min[k] = b.a_max[k] = r.joint_acceleration(k);
    b.cruise_peak = qdd;
    buckets_.push_back(b);
  } else {
    Bucket& b = buckets_.back();
    b.t1 = r.t;
    b.v_min = std::min(b.v_min, r.speed);
    b.v_max = std::max(b.v_max, r.speed);
    b.requested = std::max(b.requested, r.requested_speed);
    b.cruise_peak = std::max(b.cruise_peak, qdd);
    for (int k = 0; k < 3; ++k) {
      b.a_min[k] = std::min(b.a_min[k], r.joint_acceleration(k));
      b.a_max[k] = std::max(b.a_max[k], r.joint_acceleration(k));
    }
  }
  if (++in_bucket_ >= stride_) in_bucket_ = 0;
}

void PlotCollector::write_svg(const std::string& path, const std::string& title,
                              double max_joint_acceleration, const char* joint_label) const {
  const double xy_top = 60, xy_height = 600, v_top = xy_top + xy_height + 80, v_height = 250,
               a_top = v_top + v_height + 80, a_height = 320, height = a_top + a_height + 96;
  std::string svg;
  auto out = std::back_inserter(svg);
  fmt::format_to(out,
                 "<?xml version='1.0' encoding='UTF-8'?>\n"
                 "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' "
                 "viewBox='0 0 {0} {1}' font-family='sans-serif'>\n"
                 "<rect width='100%' height='100%' fill='white'/>\n"
                 "<text x='{2}' y='30' font-size='20'>{3}</text>\n",
                 width, height, margin, title);

  // XY path, equal scales.
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  if (!xy_.empty()) {
    x_lo = x_hi = xy_.front().x;
    y_lo = y_hi = xy_.front().y;
    for (const XyPoint& p : xy_) {
      x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x);
      y_lo = std::min(y_lo, p.y), y_hi = std::max(y_hi, p.y);
    }
  }
  const double plot_w = width - 2 * margin;
  const double span = std::max({x_hi - x_lo, (y_hi - y_lo) * plot_w / xy_height, 1e-9});
  const double xc = (x_lo + x_hi) / 2, yc = (y_lo + y_hi) / 2;
  const double y_span = span * xy_height / plot_w;
  const Axis ax{xc - span / 2, xc + span / 2, margin, width - margin};
  const Axis ay{yc - y_span / 2, yc + y_span / 2, xy_top + xy_height, xy_top};
  frame(svg, xy_top, xy_height, "XY path (blue: extruding, grey: travel)", "x [mm]", "y [mm]", ax,
        ay);
  std::vector<std::pair<double, double>> line;
  for (std::size_t i = 0; i < xy_.size(); ++i) {
    line.emplace_back(ax(xy_[i].x), ay(xy_[i].y));
    const bool last = i + 1 == xy_.size();
    if (last || xy_[i + 1].extruding != xy_[i].extruding) {
      // The next polyline starts where this one ends, so that the path has no gaps.
      if (!last) line.emplace_back(ax(xy_[i + 1].x), ay(xy_[i + 1].y));
      polyline(svg, line, xy_[i].extruding ? "#1f5fbf" : "#aaaaaa", 1.2);
      line.clear();
    }
  }

  // Speed against time.
  const double t_lo = buckets_.empty() ? 0 : buckets_.front().t0;
  const double t_hi = buckets_.empty() ? 1 : std::max(buckets_.back().t1, t_lo + 1e-9);
  double v_hi = 1e-9;
  for (const Bucket& b : buckets_) v_hi = std::max({v_hi, b.v_max, b.requested});
  const Axis at_v{t_lo, t_hi, margin, width - margin};
  const Axis av{0, v_hi * 1.1, v_top + v_height, v_top};
  frame(svg, v_top, v_height, "Path speed: planned (blue) and requested feed (orange)", "t [s]",
        "v [mm/s]", at_v, av);
  std::vector<std::pair<double, double>> upper, lower, requested;
  for (const Bucket& b : buckets_) {
    upper.emplace_back(at_v(b.t0), av(b.v_max));
    lower.emplace_back(at_v(b.t0), av(b.v_min));
    requested.emplace_back(at_v(b.t0), av(b.requested));
  }
  polyline(svg, requested, "#e07b00", 1.0, "stroke-dasharray='4 3'");
  polyline(svg, upper, "#1f5fbf", 1.2);
  polyline(svg, lower, "#1f5fbf", 0.8, "stroke-opacity='0.5'");

  // Joint accelerations against time, the y axis scaled to the data. Ramps change the speed
  // every tick and their tangential acceleration can dwarf the cruise curves: when they reach
  // more than three times the cruise peak, the axis follows the cruise peak and the ramp spikes
  // are clipped at the frame. The limits are drawn when they fall inside the range, otherwise a
  // label says how far off scale they are.
  double a_peak = 0, cruise_peak = 0;
  for (const Bucket& b : buckets_) {
    cruise_peak = std::max(cruise_peak, b.cruise_peak);
    for (int k = 0; k < 3; ++k) a_peak = std::max({a_peak, b.a_max[k], -b.a_min[k]});
  }
  const bool clipped = cruise_peak > 0 && a_peak > 3 * cruise_peak;
  const double limit = max_joint_acceleration;
  const bool has_limit = std::isfinite(limit) && limit > 0;
  double a_hi = 1.15 * (clipped ? cruise_peak : a_peak);
  if (!(a_hi > 0)) a_hi = has_limit ? 1.15 * limit : 1.0;
  const bool limit_on_scale = has_limit && limit <= a_hi;
  const Axis aa{-a_hi, a_hi, a_top + a_height, a_top};
  const auto clip = [a_hi](double v) { return std::clamp(v, -a_hi, a_hi); };
  const std::array<std::string, 3> names = joint_names(joint_label);
  frame(svg, a_top, a_height,
        limit_on_scale
            ? fmt::format("Joint accelerations, {} (red dashed: limits \u00b1{:g} mm/s^2)",
                          joint_label, limit)
            : fmt::format("Joint accelerations, {}", joint_label),
        "t [s]", "qdd [mm/s^2]", at_v, aa);
  fmt::format_to(out,
                 "<line x1='{}' y1='{:.2f}' x2='{}' y2='{:.2f}' stroke='#999' "
                 "stroke-dasharray='3 3' stroke-width='0.8'/>\n"
                 "<text x='{}' y='{:.2f}' font-size='11' text-anchor='end'>0</text>\n",
                 margin, aa(0), width - margin, aa(0), margin - 4, aa(0) + 4);
  if (limit_on_scale) {
    for (double l : {limit, -limit})
      fmt::format_to(out,
                     "<line x1='{}' y1='{:.2f}' x2='{}' y2='{:.2f}' stroke='red' "
                     "stroke-dasharray='8 5' stroke-width='1.5'/>\n",
                     margin, aa(l), width - margin, aa(l));
  }
  // Notes go under the panel's axis label, clear of the curves.
  double note_y = a_top + a_height + 56;
  const auto note = [&](const std::string& text, const char* color) {
    fmt::format_to(out, "<text x='{}' y='{}' font-size='12' fill='{}'>{}</text>\n", margin + 8,
                   note_y, color, text);
    note_y += 16;
  };
  const auto percent = [&](double v) { return fmt::format("{:.2g} %", 100 * v / limit); };
  if (has_limit && !limit_on_scale)
    note(clipped ? fmt::format("limits \u00b1{:g} mm/s^2 (off scale, cruise peak {:.3g} = {})",
                               limit, cruise_peak, percent(cruise_peak))
                 : fmt::format("limits \u00b1{:g} mm/s^2 (off scale, peak {:.3g} = {})", limit,
                               a_peak, percent(a_peak)),
         "#c00000");
  if (clipped)
    note(has_limit ? fmt::format("ramps reach {:.4g} mm/s^2 = {} of the limit (clipped at the "
                                 "frame; the axis follows the cruise ticks)",
                                 a_peak, percent(a_peak))
                   : fmt::format("ramps reach {:.4g} mm/s^2 (clipped at the frame; the axis "
                                 "follows the cruise ticks)",
                                 a_peak),
         "#555555");
  for (int k = 0; k < 3; ++k) {
    upper.clear();
    lower.clear();
    for (const Bucket& b : buckets_) {
      upper.emplace_back(at_v(b.t0), aa(clip(b.a_max[k])));
      lower.emplace_back(at_v(b.t0), aa(clip(b.a_min[k])));
    }
    polyline(svg, upper, joint_colors[k], 1.0);
    polyline(svg, lower, joint_colors[k], 1.0);
  }
  // Legend: one swatch per joint, right-aligned above the panel, clear of the curves.
  const double legend_w = 150, legend_x = width - margin - legend_w, legend_y = a_top - 26;
  for (int k = 0; k < 3; ++k) {
    const double x = legend_x + 10 + 48 * k;
    fmt::format_to(out,
                   "<line x1='{}' y1='{}' x2='{}' y2='{}' stroke='{}' stroke-width='3'/>\n"
                   "<text x='{}' y='{}' font-size='12'>{}</text>\n",
                   x, legend_y + 11, x + 18, legend_y + 11, joint_colors[k], x + 22, legend_y + 15,
                   names[static_cast<std::size_t>(k)]);
  }
  svg += "</svg>\n";

  FileOutput file(path);
  file.write(svg.data(), svg.size());
  file.close();
}

}  // namespace steadyfeed::cli
