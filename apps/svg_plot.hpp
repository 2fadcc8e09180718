#pragma once
// A self-contained SVG of a planned program: the XY path with its blends, the path speed against
// time and the joint accelerations against time with the limits drawn. Data are decimated while
// they stream in, so memory stays bounded whatever the program's length.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "steadyfeed/program.hpp"

namespace steadyfeed::cli {

// Collects decimated plot data from the tick stream and writes the SVG.
class PlotCollector {
 public:
  // Roughly `capacity` points per curve are kept [count].
  explicit PlotCollector(std::size_t capacity = 2000);

  // One tick of the stream.
  void add(const TickRecord& record);
  // Writes the SVG to `path`; throws OutputError when it cannot be written.
  void write_svg(const std::string& path, const std::string& title, double max_joint_acceleration,
                 const char* joint_label) const;

 private:
  struct XyPoint {
    double x, y;
    bool extruding;
  };
  // min/max over a time bucket of several ticks.
  struct Bucket {
    double t0 = 0, t1 = 0;
    double v_min = 0, v_max = 0;
    std::array<double, 3> a_min{}, a_max{};
  };
  void thin_xy();
  void merge_buckets();

  std::size_t capacity_;
  std::vector<XyPoint> xy_;
  double xy_spacing_ = 0;  // kept XY points are at least this far apart [mm]
  bool has_prev_ = false;
  double prev_e_ = 0;
  std::vector<Bucket> buckets_;
  std::size_t stride_ = 1;  // ticks per bucket
  std::size_t in_bucket_ = 0;
};

}  // namespace steadyfeed::cli
