#pragma once
// The panels of the --plot SVG, each drawn from a PlotCollector below a given top and returning
// the y where the next panel may start [px]. svg_plot.cpp stacks them.

#include <cstdint>
#include <string>

#include "plot_collector.hpp"

namespace steadyfeed::cli {

// The report's totals of the whole program, shown in the summary.
struct PlotTotals {
  double duration = 0;            // [s]
  double extrusion_length = 0;    // smoothed extruded path length [mm]
  double at_feed_share = 0;       // of it run at the requested feed [-]
  std::uint64_t runs = 0;         // [count]
  std::uint64_t dips = 0;         // speed dips [count]
  std::uint64_t limit_ticks = 0;  // ticks above a joint limit [count]
  double max_ripple = 0;          // [-]
  double max_deviation = 0;       // largest corner deviation [mm]
};

// What the plot says besides the collected data.
struct PlotContext {
  std::string title;                 // first line
  double speed_limit = 0;            // per-tick speed limit (tool on Cartesian) [mm/s]
  bool speed_limit_is_tool = false;  // the speed limit bounds the path speed [-]
  std::string joint_label;           // "towers A/B/C" or "axes X/Y/Z"
  PlotTotals totals;
};

// XY (or XZ) path coloured by speed, travels in grey, dips and limit ticks marked.
double draw_path_panel(std::string& svg, const PlotCollector& c, double top);
// The layers view: a grid of XY panels, one per layer of c.gallery(), at one scale.
double draw_layers_panel(std::string& svg, const PlotCollector& c, double top);
// Planned speed envelope with the requested feed.
double draw_speed_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                        double top);
// Joint accelerations' envelope with the limits, clipped at PlotCollector::clip_factor x it.
double draw_acceleration_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                               double top);
// Joint jerk (third differences of q at the servo period) on a log axis.
double draw_jerk_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                       double top);
// Histogram of the extruded length by speed, and the report's totals.
double draw_summary_panel(std::string& svg, const PlotCollector& c, const PlotContext& ctx,
                          double top);

// Joint names from a label such as "towers A/B/C" ("1", "2", "3" when there are not three).
std::array<std::string, 3> joint_names(const std::string& label);
// The joint colours of the time panels.
const char* joint_color(std::size_t joint);

}  // namespace steadyfeed::cli
