#include "plot_trace_feed.hpp"

namespace steadyfeed::cli {

void TraceFeed::flush(Trace& trace) {
  if (held_back_) pass(trace, x_, y_, v_, false, step_);
  held_back_ = false;
  open_ = false;
}

void TraceFeed::restart(Trace& trace, double x, double y, double speed, bool extruding, bool starts,
                        double speed_step) {
  if (held_back_) pass(trace, x_, y_, v_, false, speed_step);
  extruding_ = extruding;
  pass(trace, x, y, speed, starts, speed_step);
  held_back_ = false;
  open_ = true;
  x_ = x, y_ = y, v_ = speed, dx_ = 0, dy_ = 0, n_ = 0, m2_ = 0;
}

bool TraceFeed::pass_some(Trace& trace, double x, double y, double speed, double speed_step) {
  const double n2 = n_ * n_;
  if (m2_ * n2 * n2 > bound_ && held_back_) {
    pass(trace, x_, y_, v_, false, speed_step);
    n_ = 1, m2_ = 0;  // the chord now starts at the tick before: no tick strictly inside yet
  }
  if (!extruding_ || std::fabs(speed - passed_speed_) <= speed_step) return false;
  pass(trace, x, y, speed, false, speed_step);
  n_ = 0, m2_ = 0;
  return true;
}

void TraceFeed::pass(Trace& trace, double x, double y, double speed, bool starts,
                     double speed_step) {
  trace.add(
      {static_cast<float>(x), static_cast<float>(y), static_cast<float>(speed), extruding_, starts},
      speed_step);
  passed_speed_ = speed;
  step_ = speed_step;
  // The trace's tolerance only grows (on_run, thinning): read here, the slack follows it where it
  // matters, and a stale one is smaller, so safe.
  const double slack = slack_share * trace.tolerance();
  bound_ = 64 * slack * slack;  // m2 n^4 <= (8 slack)^2
}

}  // namespace steadyfeed::cli
