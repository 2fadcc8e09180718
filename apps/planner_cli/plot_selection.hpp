#pragma once
// What a --plot shows: the whole print, one layer (by index or z) or a time window, seen from
// above (XY), from the front (XZ) or layer by layer (a grid of XY panels). Parsed from the
// --plot-* options.

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "steadyfeed/io/program.hpp"

namespace steadyfeed::cli {

// The projection of the path panel.
enum class PlotView {
  xy,      // from above: x right, y up
  xz,      // from the front: x right, z up
  layers,  // a grid of XY panels, one per layer shown (plot_layers.hpp)
};

// The part of the program a plot shows; everything when no field is set.
struct PlotSelection {
  PlotView view = PlotView::xy;                      // path panel projection [-]
  std::optional<long> layer_index;                   // layer from 0, in print order [-]
  std::optional<double> layer_z;                     // layer at this z (after --translate) [mm]
  std::optional<std::pair<double, double>> time;     // window [t0, t1] [s]
  static constexpr double layer_z_tolerance = 5e-3;  // a tick within this of z is on it [mm]
};

// Parses --plot-layer ("N" or "z=Z"), --plot-time ("T0:T1", either end may be empty) and
// --plot-view ("xy", "xz", "layers"); empty strings leave the default. Throws Error(usage).
PlotSelection parse_plot_selection(const std::string& layer, const std::string& time,
                                   const std::string& view);

// Follows the layers of the tick stream: a layer is the z of the extrusion ticks; an extrusion
// tick at another z starts the next one. Travels belong to the layer before them.
class LayerTracker {
 public:
  // One tick; returns the index of its layer (-1 before the first extrusion) [-].
  long add(const TickRecord& r) noexcept {
    if (r.kind != RunKind::extrusion) return index_;
    // A layer starts where an extrusion run starts at another z, its first tick (at rest,
    // where the travel before it ended) being already there; a run whose z changes along it
    // (a vase-mode spiral, one run to the last layer) stays in the layer it started in.
    const bool new_run = r.run != run_;
    run_ = r.run;
    if (index_ < 0 || (new_run && std::abs(r.position.z() - z_) > 1e-6)) {
      ++index_;
      z_ = r.position.z();
    }
    return index_;
  }
  // Layer of the last tick [-]; its z [mm].
  long index() const noexcept { return index_; }
  double z() const noexcept { return z_; }

 private:
  long index_ = -1;
  double z_ = 0;
  std::uint64_t run_ = std::numeric_limits<std::uint64_t>::max();  // of the last extrusion tick
};

// One line for the plot's title: "whole print", "layer 12 (z = 2.6 mm)", "t = 10 .. 20 s".
std::string describe(const PlotSelection& selection, long layer, double layer_z);

}  // namespace steadyfeed::cli
