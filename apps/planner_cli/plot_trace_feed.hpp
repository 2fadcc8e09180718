#pragma once
// The ticks of a path thinned before they reach a Trace. A tick is held back while the chord
// between the ticks passed on around it provably stays within a slack of it: over k ticks from
// a passed one, every tick lies within max |x(i+1) - 2 x(i) + x(i-1)| k^2 / 8 of the chord to the
// k-th (the discrete form of |x - chord| <= max |x''| T^2 / 8). The test costs a few flops a tick,
// inline; the sleeve fitting it spares costs a square root and a dozen branches. On a cruise most
// ticks are held back; on a tight blend, at a style change or a gap, ticks are passed on.

#include <cmath>

#include "plot_trace.hpp"

namespace steadyfeed::cli {

class TraceFeed {
 public:
  // Share of the trace's tolerance a held-back tick may lie off the chord [-].
  static constexpr double slack_share = 0.25;

  // One tick at (x, y) [mm] (in double: the floats of TracePoint are too coarse for second
  // differences) at `speed` [mm/s]; `starts`: the path was interrupted before it; `speed_step`
  // as in Trace::add [mm/s]. An extruding tick whose speed moved more than a step from the last
  // tick passed on is passed on, so the trace sees each step of its speed styles.
  void add(Trace& trace, double x, double y, double speed, bool extruding, bool starts,
           double speed_step) {
    if (!open_ || starts || extruding != extruding_)
      return restart(trace, x, y, speed, extruding, starts, speed_step);
    const double ex = x - x_, ey = y - y_;        // first difference into this tick
    const double ddx = ex - dx_, ddy = ey - dy_;  // second difference at the tick before
    const double dd = ddx * ddx + ddy * ddy;
    n_ += 1;
    if (n_ >= 2 && dd > m2_) m2_ = dd;  // the tick before is strictly inside the chord's span
    const double n2 = n_ * n_;
    bool held = true;
    if (m2_ * n2 * n2 > bound_ || (extruding && std::fabs(speed - passed_speed_) > speed_step))
      held = !pass_some(trace, x, y, speed, speed_step);
    x_ = x, y_ = y, v_ = speed, dx_ = ex, dy_ = ey;
    held_back_ = held;
  }
  // Passes the last tick on if it was held back; call where the path ends (before a gap handled
  // by another trace, and after the last tick).
  void flush(Trace& trace);

 private:
  // A path starts or its style changes: the tick held back and this one are passed on.
  void restart(Trace& trace, double x, double y, double speed, bool extruding, bool starts,
               double speed_step);
  // The chord to (x, y) could miss a held-back tick, or the speed moved a step: passes on the
  // tick before and, if the speed still moved a step, this one (then true).
  bool pass_some(Trace& trace, double x, double y, double speed, double speed_step);
  void pass(Trace& trace, double x, double y, double speed, bool starts, double speed_step);

  bool open_ = false;        // a path is in progress
  bool extruding_ = false;   // style of the last tick
  bool held_back_ = false;   // the last tick was not passed on
  double x_ = 0, y_ = 0;     // position of the last tick [mm]
  double v_ = 0;             // its speed [mm/s]
  double dx_ = 0, dy_ = 0;   // its first difference [mm]
  double n_ = 0;             // ticks since the last one passed on [count]
  double m2_ = 0;            // largest squared second difference strictly between [mm^2]
  double bound_ = 0;         // (8 slack)^2: m2 n^4 above it passes a tick on [mm^2]
  double passed_speed_ = 0;  // of the last tick passed on [mm/s]
  double step_ = 1;          // speed step of the last pass [mm/s]
};

}  // namespace steadyfeed::cli
