#pragma once
// Small helpers that write SVG text for the plot panels: axes, frames, labels, the speed colour
// scale. Coordinates are pixels of the picture; every helper appends to a std::string.

#include <string>

namespace steadyfeed::cli::svg {

// A linear map from data [lo, hi] to pixels [p_lo, p_hi] (p_hi < p_lo for a y axis).
struct Axis {
  double lo, hi, p_lo, p_hi;  // [data unit], [px]
  double operator()(double v) const {
    return hi > lo ? p_lo + (v - lo) / (hi - lo) * (p_hi - p_lo) : (p_lo + p_hi) / 2;
  }
};

// A panel's plot area [px].
struct Box {
  double x, y, w, h;
};

// Picture width and the panels' left and right margin [px].
inline constexpr double width = 1000, margin = 70;
// The plot area of a panel of height `h` at `top` [px].
inline Box panel_box(double top, double h) {
  return {margin, top, width - 2 * margin, h};
}

// Escapes &, <, > and quotes for text and attribute values.
std::string escape(const std::string& text);
// Text at (x, y); `anchor` start, middle or end.
void text(std::string& svg, double x, double y, double size, const std::string& content,
          const char* anchor = "start", const char* color = "#222");
// The background, border, title and axis labels of a panel, with the axes' end values.
void frame(std::string& svg, const Box& box, const std::string& title, const std::string& x_label,
           const std::string& y_label);
// Ticks and grid lines at round values of `axis` along y (or along x when `along_x`).
void grid(std::string& svg, const Box& box, const Axis& axis, bool along_x);
// A horizontal line across `box` at pixel y.
void hline(std::string& svg, const Box& box, double y, const char* color, const char* dash,
           double stroke);

// The speed colour scale: `colors` steps from slow (dark blue) to fast (yellow).
inline constexpr int colors = 8;
const char* speed_color(int step);
// The step of speed v on a scale to v_max [mm/s].
int speed_step(double v, double v_max);

}  // namespace steadyfeed::cli::svg
