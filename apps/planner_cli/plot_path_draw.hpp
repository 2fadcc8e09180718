#pragma once
// Drawing a Trace into a panel, shared by the path panel and the per-layer grid: the frame that
// maps millimetres to pixels at one scale, the trace simplified to the output tolerance, the
// paths by speed step and the speed legend.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "plot_trace.hpp"
#include "svg_writer.hpp"

namespace steadyfeed::cli {

// Data [mm] to pixels with equal scales.
struct PathFrame {
  svg::Axis x, y;
  double scale;  // [px/mm]
};

// The frame of box `b` [px] that holds [lo, hi] [mm] (padded by 3 % and 0.5 mm), centred.
PathFrame fit_path_frame(Eigen::Vector2d lo, Eigen::Vector2d hi, const svg::Box& b);
// The points of `trace` again at PlotCollector::output_tolerance pixels of a frame of `scale`
// [px/mm]; `peak_speed` [mm/s] sets the speed step, as in the collector.
std::vector<TracePoint> output_points(const Trace& trace, double scale, double peak_speed);
// The points as <path> elements, one per speed step and one for travels, extrusion `width` px
// wide (travels about half), coloured on a scale to `v_max` [mm/s]; later points over earlier.
void draw_trace(std::string& svg, const std::vector<TracePoint>& pts, const PathFrame& f,
                double v_max, double width);
// The speed colour legend at pixel y, to `v_max` [mm/s]; with the dip and limit marks if `marks`.
void draw_speed_legend(std::string& svg, double y, double v_max, bool marks);

}  // namespace steadyfeed::cli
