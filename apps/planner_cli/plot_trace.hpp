#pragma once
// A 2-D polyline kept within a point budget while it streams in: each point is dropped when the
// chord from the last kept point passes within `tolerance` of it (sleeve fitting, Zhao and
// Saalfeld 1997: a cone of allowed chord directions narrowed by each point, O(1) per point).
// When the budget fills, the tolerance doubles and the kept points are simplified again, so
// memory stays bounded whatever the program's length and the picture loses detail evenly.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace steadyfeed::cli {

// One kept point; the segment from the point before ends here and is drawn in this style.
struct TracePoint {
  float x = 0, y = 0;      // projected position [mm]
  float speed = 0;         // path speed here [mm/s]
  bool extruding = false;  // the segment into this point extrudes [-]
  bool starts = false;     // no segment into this point (first, or after a gap) [-]
};

class Trace {
 public:
  // Keeps about `capacity` points [count]; starts with `tolerance` [mm].
  Trace(std::size_t capacity, double tolerance);

  // One point. `starts`: the path was interrupted before it. Speeds of extruding points differ
  // from the style's speed by more than `speed_step` [mm/s] keep the point before.
  void add(const TracePoint& p, double speed_step) {
    // The common case, inline: the radial pass of sleeve fitting. Within a tolerance of the last
    // point the sleeve saw, a point of the same style becomes the candidate without narrowing
    // the sleeve; the chord error stays below two tolerances.
    if (has_pending_ && !p.starts && p.extruding == style_.extruding &&
        (!p.extruding || std::fabs(p.speed - style_.speed) <= speed_step) && near_fed(p)) {
      pending_ = p;
      return;
    }
    add_slow(p, speed_step);
  }
  // Keeps the last point seen; call before reading points().
  void finish();

  const std::vector<TracePoint>& points() const noexcept { return points_; }
  // The chord tolerance in force [mm].
  double tolerance() const noexcept { return tol_; }
  // Raises the tolerance to `tol` [mm] if it is lower (the sleeve in force starts anew).
  void raise_tolerance(double tol) noexcept {
    if (tol > tol_) tol_ = tol, sleeve_.open = false;
  }

 private:
  struct Sleeve {
    bool open = false;                              // a cone is in force
    double lo_x = 0, lo_y = 0, hi_x = 0, hi_y = 0;  // its clockwise and counter-clockwise edges
  };
  void keep(const TracePoint& p);
  bool same_style(const TracePoint& a, const TracePoint& b, double speed_step) const;
  // Adds `p` against the anchor; false when the chord to it leaves the sleeve.
  bool fits(const TracePoint& p);
  // p is within a tolerance of the last point fits() or keep() saw.
  bool near_fed(const TracePoint& p) const {
    const double dx = p.x - fed_x_, dy = p.y - fed_y_;
    return dx * dx + dy * dy < tol_ * tol_;
  }
  void add_slow(const TracePoint& p, double speed_step);
  // p is farther than the tolerance from the last kept point.
  bool far_from_anchor(const TracePoint& p) const;
  void thin();

  std::size_t capacity_;
  double tol_;
  std::vector<TracePoint> points_;
  TracePoint style_;    // first point of the current style run
  TracePoint pending_;  // last point seen, not yet kept
  bool has_pending_ = false;
  Sleeve sleeve_;
  double speed_step_ = 0;         // of the last add() [mm/s]
  double fed_x_ = 0, fed_y_ = 0;  // last point the sleeve saw [mm]
};

}  // namespace steadyfeed::cli
