#pragma once
// The speed profile of one run from rest to rest: each stretch of the path (a line, a blend, or
// part of a line between two polyline vertices) has its own speed cap and acceleration; the
// profile cruises at every cap it can reach and changes speed at constant acceleration only
// where it must, as late (and as early) as possible, like every firmware lookahead planner, but
// along the smoothed path (docs/math.md, "Speed profile"). A stretch with a jerk limit changes
// speed by S-curves instead (s_curve.hpp). Planning time: allocates, throws Error.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/speed_profile.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/s_curve.hpp"

namespace steadyfeed {

// One stretch of a run's path, in path order.
struct SpeedStretch {
  double length = 0;        // arc length [mm], >= 0
  double cap = 0;           // highest speed on it [mm/s], > 0
  double acceleration = 0;  // tangential acceleration of speed changes on it [mm/s^2], > 0
  // Jerk of speed changes on it [mm/s^3]: 0 for constant-acceleration ramps, > 0 for S-curves
  // that start and end at zero acceleration (s_curve.hpp).
  double jerk = 0;
};

// A planned profile that owns its pieces; view() is what the stepper takes.
struct PlannedProfile {
  std::vector<ProfilePiece<double>> pieces;  // in time order, the first at t = 0
  double length = 0;                         // run length [mm]
  std::int64_t ticks = 0;                    // servo periods from start to end [-]
  double period = 0;                         // servo period [s]
  double end_time = 0;                       // when the tool comes to rest, <= ticks * period [s]

  // The stepper's view; valid while this object lives and is not changed.
  PiecewiseProfile<double> view() const noexcept {
    return {pieces.data(), pieces.size(), length, ticks, period, end_time};
  }
};

namespace detail {

// Throws Error(config) for a stretch that is not a finite, positive speed cap, acceleration, a
// non-negative length and a finite, non-negative jerk.
inline void check_stretch(const SpeedStretch& st, std::size_t i) {
  if (!(std::isfinite(st.length) && st.length >= 0 && std::isfinite(st.cap) && st.cap > 0 &&
        std::isfinite(st.acceleration) && st.acceleration > 0))
    throw Error(ErrorKind::config, "speed stretch " + std::to_string(i) +
                                       " needs a length >= 0 mm, a speed cap > 0 "
                                       "mm/s and an acceleration > 0 mm/s^2 (got " +
                                       std::to_string(st.length) + ", " + std::to_string(st.cap) +
                                       ", " + std::to_string(st.acceleration) + ")");
  if (!(std::isfinite(st.jerk) && st.jerk >= 0))
    throw Error(ErrorKind::config, "speed stretch " + std::to_string(i) +
                                       " needs a jerk >= 0 mm/s^3, 0 for none (got " +
                                       std::to_string(st.jerk) + ")");
}

// The highest speed [mm/s] a change from w [mm/s] reaches over stretch `st` (or, read
// backwards, can be brought down to w from): v^2 = w^2 + 2 a L, or the S-curve's when the
// stretch has a jerk limit.
inline double reachable_speed(const SpeedStretch& st, double w) {
  if (st.jerk > 0) return s_curve_reach(w, st.length, st.acceleration, st.jerk);
  return std::sqrt(w * w + 2 * st.acceleration * st.length);
}

// Appends a piece, or extends the last one when it continues it (same acceleration, same speed
// where they meet): a long ramp or cruise over many stretches stays one piece.
inline void push_piece(std::vector<ProfilePiece<double>>& out, double t0, double s0, double v0,
                       double a) {
  if (!out.empty()) {
    const ProfilePiece<double>& last = out.back();
    const double tau = t0 - last.t0;
    const double v_end = last.v0 + last.a0 * tau;
    if (last.j == 0 && last.a0 == a && std::fabs(v_end - v0) <= 1e-9 * std::max(1.0, v0)) return;
  }
  out.push_back({t0, s0, v0, a, 0.0});
}

}  // namespace detail

// Speeds [mm/s] at the N + 1 joints of N stretches: 0 at the start, `end_speed` at the end, and
// at every inner joint the highest speed that both neighbouring caps allow and that can be
// reached from the start and brought down to `end_speed` at the end (forward and backward passes
// over v^2 = w^2 + 2 a L, or the S-curve's distance on stretches with a jerk limit). An
// infinite end_speed leaves the end free, as if the path went on.
inline std::vector<double> junction_speeds(const std::vector<SpeedStretch>& stretches,
                                           double end_speed = 0) {
  const std::size_t n = stretches.size();
  std::vector<double> w(n + 1, 0.0);
  w[n] = end_speed;
  for (std::size_t i = 0; i < n; ++i) detail::check_stretch(stretches[i], i);
  for (std::size_t i = 1; i < n; ++i) {
    const SpeedStretch& before = stretches[i - 1];
    w[i] = std::min({before.cap, stretches[i].cap, detail::reachable_speed(before, w[i - 1])});
  }
  for (std::size_t i = n - 1; i >= 1; --i)
    w[i] = std::min(w[i], detail::reachable_speed(stretches[i], w[i + 1]));
  return w;
}

// Appends the pieces of a stretch with a jerk limit from joint speed w0 to w1 [mm/s], starting
// at time t and arc length s (both advanced): an S-curve up to its cap, a cruise and an S-curve
// down, or up and down through a lower peak when the stretch is too short for the cap. Every
// change starts and ends at zero acceleration, so the acceleration is continuous at the joints.
inline void append_s_curve_stretch(const SpeedStretch& st, double w0, double w1, double& t,
                                   double& s, std::vector<ProfilePiece<double>>& out) {
  const double A = st.acceleration, J = st.jerk;
  w0 = std::min(w0, st.cap);
  w1 = std::min(w1, st.cap);
  double peak = st.cap;
  double up = s_curve_distance(w0, peak, A, J), down = s_curve_distance(peak, w1, A, J);
  if (up + down > st.length) {
    peak = s_curve_peak(w0, w1, st.cap, st.length, A, J);
    up = s_curve_distance(w0, peak, A, J);
    down = s_curve_distance(peak, w1, A, J);
  }
  // A cruise left over by the rounding of the peak is not worth a piece.
  const double cruise = st.length - up - down;
  const double end = s + st.length;
  append_s_curve(w0, peak, A, J, t, s, out);
  if (cruise > 1e-12 * std::max(1.0, st.length)) {
    detail::push_piece(out, t, s, peak, 0.0);
    t += cruise / peak;
    s += cruise;
  }
  append_s_curve(peak, w1, A, J, t, s, out);
  s = end;
}

// Appends the pieces of stretch `st` from joint speed w0 to w1 [mm/s], starting at time t and
// arc length s (both advanced): a ramp up at the stretch's acceleration, a cruise at its cap
// and a ramp down, or up and down through a lower peak when the stretch is too short; S-curves
// instead of ramps when the stretch has a jerk limit.
inline void append_stretch(const SpeedStretch& st, double w0, double w1, double& t, double& s,
                           std::vector<ProfilePiece<double>>& out) {
  if (st.jerk > 0) return append_s_curve_stretch(st, w0, w1, t, s, out);
  const double a = st.acceleration;
  w0 = std::min(w0, st.cap);
  w1 = std::min(w1, st.cap);
  double peak = st.cap;
  double up = (peak * peak - w0 * w0) / (2 * a), down = (peak * peak - w1 * w1) / (2 * a);
  if (up + down > st.length) {  // no cruise: the two ramps meet below the cap
    peak = std::min(st.cap, std::sqrt(std::max((w0 * w0 + w1 * w1 + 2 * a * st.length) / 2, 0.0)));
    up = std::clamp((peak * peak - w0 * w0) / (2 * a), 0.0, st.length);
    down = std::max(st.length - up, 0.0);
  }
  const double cruise = std::max(st.length - up - down, 0.0);
  const double end = s + st.length;
  if (up > 0 && peak > w0) {
    detail::push_piece(out, t, s, w0, a);
    t += (peak - w0) / a;
    s += up;
  }
  if (cruise > 0) {
    detail::push_piece(out, t, s, peak, 0.0);
    t += cruise / peak;
    s += cruise;
  }
  if (down > 0 && peak > w1) {
    detail::push_piece(out, t, s, peak, -a);
    t += (peak - w1) / a;
  }
  s = end;
}

// The profile over `stretches` (in path order) from rest to rest, ending on a whole servo tick
// of `period` [s] (after a rest of less than one period). Throws Error(config) for a stretch with a
// bad cap, acceleration or length, Error(input) for a run of zero length.
//
//   const PlannedProfile p = plan_profile({{10, 40, 1000}, {0.5, 12, 1000}, {10, 40, 1000}}, 1e-3);
//   Stepper stepper(path, p.view(), StepperMode::exact);
inline PlannedProfile plan_profile(const std::vector<SpeedStretch>& stretches, double period) {
  if (!(std::isfinite(period) && period > 0))
    throw Error(ErrorKind::config, "servo period must be a positive number of s");
  const std::vector<double> w = junction_speeds(stretches);
  PlannedProfile p;
  p.period = period;
  double t = 0, s = 0;
  for (std::size_t i = 0; i < stretches.size(); ++i)
    append_stretch(stretches[i], w[i], w[i + 1], t, s, p.pieces);
  p.length = s;
  if (p.pieces.empty() || !(s > 0)) throw Error(ErrorKind::input, "cannot plan a run of no length");
  // The tool comes to rest at t and stays there until the next whole tick, which is the run's
  // last: the motion itself is not changed to fit the servo period, so what was checked holds.
  p.ticks = static_cast<std::int64_t>(detail::whole_ticks(t / period));
  p.end_time = std::min(t, static_cast<double>(p.ticks) * period);
  return p;
}

}  // namespace steadyfeed
