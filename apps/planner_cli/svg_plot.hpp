#pragma once
// The --plot SVG of a planned program: the path coloured by speed with its dips and limit ticks
// marked, the planned and requested speed, joint acceleration and joint jerk against time (min/max
// envelopes per pixel column), and a summary (extruded length by speed, the report's totals).
// The data come from a PlotCollector fed tick by tick, in bounded memory.

#include <string>

#include "plot_collector.hpp"
#include "plot_panels.hpp"

namespace steadyfeed::cli {

// Writes the SVG of `collector` (finish() called) to `path`; throws OutputError when it cannot
// be written.
void write_svg(const std::string& path, const PlotCollector& collector, const PlotContext& ctx);

}  // namespace steadyfeed::cli
