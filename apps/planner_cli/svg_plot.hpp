#pragma once
// A self-contained SVG of a planned program: the XY path with its blends (extrusion runs in blue,
// by run kind, other runs in grey), the path speed against time and the joint accelerations
// against time with a legend. The acceleration axis is scaled to the data: 1.15 x the largest
// |qdd|, or, when the ramps reach more than three times the cruise peak, 1.15 x the cruise peak
// with the ramp spikes clipped at the frame and labelled. The limits are drawn when they fall
// inside the range, otherwise a label gives them with the peaks as percentages of the limit.
// Data are decimated while they stream in, so memory stays bounded whatever the program's length.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "steadyfeed/io/program.hpp"

namespace steadyfeed::cli {

// Collects decimated plot data from the tick stream and writes the SVG.
class PlotCollector {
 public:
  // Roughly `capacity` points per curve are kept [count].
  explicit PlotCollector(std::size_t capacity = 2000);

  // One tick of the stream.
  void add(const TickRecord& record);
  // Writes the SVG to `path`; throws OutputError when it cannot be written. `joint_label` names
  // the joints as "<group> N1/N2/N3" (e.g. "towers A/B/C"); the legend uses N1, N2, N3.
  void write_svg(const std::string& path, const std::string& title, double max_joint_acceleration,
                 const char* joint_label) const;

 private:
  struct XyPoint {
    double x, y;
    bool extruding;  // of an extrusion run
    bool rest;       // speed 0: kept by thinning while it can be
  };
  // min/max over a time bucket of several ticks.
  struct Bucket {
    double t0 = 0, t1 = 0;
    double v_min = 0, v_max = 0;
    double requested = 0;  // highest requested feed over the bucket [mm/s]
    std::array<double, 3> a_min{}, a_max{};
    double cruise_peak = 0;  // largest |qdd| over its cruise ticks (speed as the tick before)
  };
  // XY points kept [count]: a slicer program alternates extrusion and travel thousands of
  // times, and every change of kind is a point the drawing needs.
  std::size_t xy_capacity() const { return 20 * capacity_; }
  void thin_xy();
  void merge_buckets();

  std::size_t capacity_;
  std::vector<XyPoint> xy_;
  double xy_spacing_ = 0;  // kept XY points are at least this far apart [mm]
  double prev_speed_ = 0;  // speed of the previous tick [mm/s]
  std::vector<Bucket> buckets_;
  std::size_t stride_ = 1;  // ticks per bucket
  std::size_t in_bucket_ = 0;
};

}  // namespace steadyfeed::cli
