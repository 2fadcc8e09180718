#include "svg_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

namespace steadyfeed::cli::svg {

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void text(std::string& svg, double x, double y, double size, const std::string& content,
          const char* anchor, const char* color) {
  fmt::format_to(
      std::back_inserter(svg),
      "<text x='{:.1f}' y='{:.1f}' font-size='{}' text-anchor='{}' fill='{}'>{}</text>\n", x, y,
      size, anchor, color, escape(content));
}

void frame(std::string& svg, const Box& b, const std::string& title, const std::string& x_label,
           const std::string& y_label) {
  fmt::format_to(std::back_inserter(svg),
                 "<rect x='{}' y='{}' width='{}' height='{}' fill='#fbfbfb' stroke='#444'/>\n", b.x,
                 b.y, b.w, b.h);
  fmt::format_to(std::back_inserter(svg),
                 "<text x='{}' y='{}' font-size='15' font-weight='bold'>{}</text>\n", b.x, b.y - 8,
                 escape(title));
  text(svg, b.x + b.w / 2, b.y + b.h + 30, 12, x_label, "middle");
  fmt::format_to(std::back_inserter(svg),
                 "<text x='18' y='{0}' font-size='12' text-anchor='middle' "
                 "transform='rotate(-90 18 {0})'>{1}</text>\n",
                 b.y + b.h / 2, escape(y_label));
}

namespace {
// A round step giving about `count` ticks over `span`.
double nice_step(double span, int count) {
  const double raw = span / count, p = std::pow(10, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}
}  // namespace

void grid(std::string& svg, const Box& b, const Axis& a, bool along_x) {
  const double lo = std::min(a.lo, a.hi), hi = std::max(a.lo, a.hi);
  if (!(hi > lo) || !std::isfinite(hi - lo)) return;
  const double step = nice_step(hi - lo, along_x ? 8 : 5);
  auto out = std::back_inserter(svg);
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    const double p = a(v), shown = std::fabs(v) < 1e-9 * step ? 0.0 : v;
    if (along_x) {
      fmt::format_to(out, "<line x1='{0:.1f}' y1='{1}' x2='{0:.1f}' y2='{2}' stroke='#e2e2e2'/>\n",
                     p, b.y, b.y + b.h);
      text(svg, p, b.y + b.h + 14, 10, fmt::format("{:g}", shown), "middle", "#444");
    } else {
      fmt::format_to(out, "<line x1='{1}' y1='{0:.1f}' x2='{2}' y2='{0:.1f}' stroke='#e2e2e2'/>\n",
                     p, b.x, b.x + b.w);
      text(svg, b.x - 4, p + 3.5, 10, fmt::format("{:g}", shown), "end", "#444");
    }
  }
}

void hline(std::string& svg, const Box& b, double y, const char* color, const char* dash,
           double stroke) {
  fmt::format_to(std::back_inserter(svg),
                 "<line x1='{}' y1='{:.1f}' x2='{}' y2='{:.1f}' stroke='{}' stroke-dasharray='{}' "
                 "stroke-width='{}'/>\n",
                 b.x, y, b.x + b.w, y, color, dash, stroke);
}

const char* speed_color(int step) {
  // viridis, 8 steps
  static constexpr const char* table[colors] = {"#440154", "#46327e", "#365c8d", "#277f8e",
                                                "#1fa187", "#4ac16d", "#a0da39", "#fde725"};
  return table[std::clamp(step, 0, colors - 1)];
}

int speed_step(double v, double v_max) {
  if (!(v_max > 0)) return colors - 1;
  return std::clamp(static_cast<int>(v / v_max * colors), 0, colors - 1);
}

}  // namespace steadyfeed::cli::svg
