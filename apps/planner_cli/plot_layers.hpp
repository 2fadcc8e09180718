#pragma once
// The layers of a --plot-view layers grid, collected while the ticks stream in: every layer
// whose index is a multiple of a stride, the stride doubling whenever more than `budget` layers
// would be kept, layer 1 and the last layer; so an evenly spaced selection of at most
// budget + 2 layers, each a Trace of bounded size, whatever the number of layers. Layer 1 is
// always among them because a first layer is often only a purge line (benchy's, at z = 0.2 mm
// where the object starts at 0.3): layer 1 is then the object's first layer, which the owner
// looks at first.

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "plot_trace.hpp"

namespace steadyfeed::cli {

// One layer's path and what its extrusion covers.
struct GalleryLayer {
  long index = 0;                      // layer from 0, as LayerTracker counts [-]
  double z = 0;                        // its z [mm]
  Trace trace;                         // its ticks, travels after it included
  Eigen::Vector2d lo{1, 1}, hi{0, 0};  // XY box of its extrusion ticks; empty when lo > hi [mm]
  double z_lo = 0, z_hi = 0;           // z range of its extrusion ticks [mm]
  GalleryLayer(long i, double layer_z, std::size_t points, double tolerance)
      : index(i), z(layer_z), trace(points, tolerance) {}
};

class LayerGallery {
 public:
  // At most `budget` strided layers plus layer 1 and the last [count]; `points` per layer [count];
  // `tolerance` the traces start with [mm].
  LayerGallery(std::size_t budget, std::size_t points, double tolerance);

  // The layer `index` at `z` [mm] becomes the current one (index above the last).
  void start(long index, double z);
  // The current layer's trace; start() called before.
  Trace& trace() noexcept { return current_->trace; }
  // An extrusion tick of the current layer at (x, y, z) [mm].
  void extruded(double x, double y, double z) {
    GalleryLayer& l = *current_;
    if (l.lo.x() > l.hi.x()) l.lo = l.hi = {x, y}, l.z_lo = l.z_hi = z;
    l.lo = l.lo.cwiseMin(Eigen::Vector2d(x, y));
    l.hi = l.hi.cwiseMax(Eigen::Vector2d(x, y));
    l.z_lo = std::min(l.z_lo, z), l.z_hi = std::max(l.z_hi, z);
    if (l.index == 0) return;
    if (upper_lo_.x() > upper_hi_.x()) upper_lo_ = upper_hi_ = {x, y};
    upper_lo_ = upper_lo_.cwiseMin(Eigen::Vector2d(x, y));
    upper_hi_ = upper_hi_.cwiseMax(Eigen::Vector2d(x, y));
  }
  // Raises the tolerance of the current trace and of those to come to `tol` [mm].
  void raise_tolerance(double tol);
  // Ends the last layer; call once, after the last tick.
  void finish();

  // The layers shown, in print order (after finish()).
  const std::vector<GalleryLayer>& layers() const noexcept { return kept_; }
  // Stride of the strided layers [count].
  long stride() const noexcept { return stride_; }
  // XY box of the extrusion ticks of every layer but layer 0, shown or not; empty when lo > hi
  // [mm]. The grid's frame: a first layer is often a purge line across the bed, which would
  // shrink every other panel to a corner of its own.
  const Eigen::Vector2d& upper_lo() const noexcept { return upper_lo_; }
  const Eigen::Vector2d& upper_hi() const noexcept { return upper_hi_; }

 private:
  // Keeps the current layer if its index is on the stride (doubling the stride when full) or
  // if it is the `last`.
  void close_current(bool last);

  std::size_t budget_, points_;
  double tolerance_;
  long stride_ = 1;
  std::vector<GalleryLayer> kept_;
  std::optional<GalleryLayer> current_;  // the layer being collected
  Eigen::Vector2d upper_lo_{1, 1}, upper_hi_{0, 0};
};

}  // namespace steadyfeed::cli
