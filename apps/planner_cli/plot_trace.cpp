#include "plot_trace.hpp"

#include <cmath>

namespace steadyfeed::cli {

Trace::Trace(std::size_t capacity, double tolerance)
    : capacity_(capacity < 64 ? 64 : capacity), tol_(tolerance) {
  points_.reserve(capacity_ + 1);
}

bool Trace::same_style(const TracePoint& a, const TracePoint& b, double speed_step) const {
  if (a.extruding != b.extruding) return false;
  return !a.extruding || std::fabs(a.speed - b.speed) <= speed_step;
}

void Trace::keep(const TracePoint& p) {
  points_.push_back(p);
  fed_x_ = p.x, fed_y_ = p.y;
  sleeve_.open = false;
  if (points_.size() > capacity_) thin();
}

bool Trace::fits(const TracePoint& p) {
  fed_x_ = p.x, fed_y_ = p.y;
  const TracePoint& a = points_.back();
  const double ux = p.x - a.x, uy = p.y - a.y;
  const double d2 = ux * ux + uy * uy;
  if (d2 <= tol_ * tol_) return true;  // inside the anchor's circle: any chord passes
  Sleeve& s = sleeve_;
  if (s.open && (s.lo_x * uy - s.lo_y * ux < 0 || ux * s.hi_y - uy * s.hi_x < 0)) return false;
  // The cone of chords through the circle of radius tol about p: u turned by -+asin(tol / d),
  // scaled by d (only the signs of cross products are read, so the edges need no norm).
  const double cs = std::sqrt(d2 - tol_ * tol_), sn = tol_;
  const double lx = ux * cs + uy * sn, ly = uy * cs - ux * sn;
  const double hx = ux * cs - uy * sn, hy = uy * cs + ux * sn;
  if (!s.open) {
    s = {true, lx, ly, hx, hy};
  } else {
    if (s.lo_x * ly - s.lo_y * lx > 0) s.lo_x = lx, s.lo_y = ly;
    if (hx * s.hi_y - hy * s.hi_x > 0) s.hi_x = hx, s.hi_y = hy;
  }
  return true;
}

void Trace::add_slow(const TracePoint& p, double speed_step) {
  speed_step_ = speed_step;
  if (points_.empty() || p.starts) {
    if (has_pending_) keep(pending_);
    has_pending_ = false;
    TracePoint first = p;
    first.starts = true;
    keep(first);
    style_ = first;
    return;
  }
  if (!same_style(style_, p, speed_step)) {
    // A style run shorter than the tolerance is drawn in the next one's style: so the points
    // kept are bounded by the path's length over the tolerance, however often styles change.
    if (has_pending_ && far_from_anchor(pending_)) keep(pending_);
    style_ = p;
    fits(p);
  } else if (has_pending_ && !fits(p)) {
    keep(pending_);
    fits(p);
  } else if (!has_pending_) {
    fits(p);
  }
  pending_ = p;
  has_pending_ = true;
}

void Trace::finish() {
  if (has_pending_) keep(pending_);
  has_pending_ = false;
}

bool Trace::far_from_anchor(const TracePoint& p) const {
  const TracePoint& a = points_.back();
  const double dx = p.x - a.x, dy = p.y - a.y;
  return dx * dx + dy * dy > tol_ * tol_;
}

void Trace::thin() {
  // Each pass doubles the tolerance; 64 passes reach any float range.
  for (int pass = 0; pass < 64 && points_.size() > capacity_ / 2; ++pass) {
    tol_ *= 2;
    std::vector<TracePoint> old;
    old.swap(points_);
    points_.reserve(capacity_ + 1);
    has_pending_ = false;
    sleeve_.open = false;
    const std::size_t cap = capacity_;
    capacity_ = old.size() + 1;  // no nested thinning while the old points are replayed
    const double step = speed_step_;
    for (const TracePoint& p : old) add(p, step);
    finish();
    capacity_ = cap;
  }
}

}  // namespace steadyfeed::cli
