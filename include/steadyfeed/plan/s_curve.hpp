#pragma once
// Jerk-limited speed changes (docs/math.md, "Jerk-limited transitions"): a change from v0 to v1
// at acceleration limit A and jerk limit J starts and ends at zero acceleration, the
// acceleration ramping at constant jerk, so that it has no step anywhere. This header holds its
// closed forms (time, distance, the speed reachable over a distance) and the pieces it is made
// of; feed_planner.hpp uses them in place of constant-acceleration ramps when a stretch has a
// jerk limit. Planning time: allocates (appending pieces), no exceptions.

#include <algorithm>
#include <cmath>
#include <vector>

#include "steadyfeed/core/speed_profile.hpp"

namespace steadyfeed {

// Duration [s] of a jerk-limited speed change of |dv| [mm/s] at acceleration limit A [mm/s^2]
// and jerk limit J [mm/s^3]: |dv|/A + A/J when the acceleration reaches A (|dv| >= A^2/J),
// else 2 sqrt(|dv|/J), a triangle in acceleration.
inline double s_curve_duration(double dv, double A, double J) {
  const double d = std::fabs(dv);
  return d >= A * A / J ? d / A + A / J : 2 * std::sqrt(d / J);
}

// Distance [mm] of a jerk-limited change from v0 to v1 [mm/s]: the speed is point-symmetric
// about the change's midpoint, so the mean speed is (v0 + v1) / 2.
inline double s_curve_distance(double v0, double v1, double A, double J) {
  return 0.5 * (v0 + v1) * s_curve_duration(v1 - v0, A, J);
}

// The highest speed [mm/s] a jerk-limited change from v0 >= 0 [mm/s] reaches over distance
// L >= 0 [mm] (s_curve_distance(v0, v, A, J) = L), in closed form: a quadratic in dv when the
// acceleration reaches A, else the cubic x^3 + 2 v0 x = L sqrt(J) in x = sqrt(dv), solved by
// Newton's method from above (the cubic is convex for x >= 0, so the iterates decrease to the
// root). The same speed, read backwards, is the highest one that can be brought down to v0.
inline double s_curve_reach(double v0, double L, double A, double J) {
  if (!(L > 0)) return v0;
  const double knee = A * A / J;  // speed change at which the acceleration just reaches A
  if (L >= s_curve_distance(v0, v0 + knee, A, J)) {
    // dv^2 + b dv + c = 0, c <= 0; the root in the form without cancellation.
    const double b = 2 * v0 + knee, c = 2 * A * (v0 * A / J - L);
    return v0 + (-2 * c) / (b + std::sqrt(b * b - 4 * c));
  }
  const double q = L * std::sqrt(J);
  double x = std::cbrt(q);
  if (v0 > 0) x = std::min(x, q / (2 * v0));
  for (int i = 0; i < 60; ++i) {
    const double f = x * (x * x + 2 * v0) - q;
    if (!(f > 0)) break;
    const double next = x - f / (3 * x * x + 2 * v0);
    if (!(next < x)) break;
    x = std::max(next, 0.0);
  }
  return v0 + x * x;
}

// Peak speed [mm/s] of a stretch of length L [mm] entered at w0 and left at w1 [mm/s] whose
// two changes (up to the peak, down from it) take all of L: the root of
// s_curve_distance(w0, p) + s_curve_distance(p, w1) = L, which increases with p, by bisection
// in [max(w0, w1), cap] (the caller has checked that the cap itself does not fit).
inline double s_curve_peak(double w0, double w1, double cap, double L, double A, double J) {
  double lo = std::max(w0, w1), hi = cap;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double need = s_curve_distance(w0, mid, A, J) + s_curve_distance(mid, w1, A, J);
    (need <= L ? lo : hi) = mid;
  }
  return lo;
}

// Appends the pieces of a jerk-limited change from v0 to v1 [mm/s] starting at time t [s] and
// arc length s [mm] (both advanced): jerk +-J until the acceleration reaches its peak, the peak
// held while needed, jerk -+J back to zero. The peak is A, or sqrt(J |v1 - v0|) when the change
// is too small to reach A. Nothing is appended for no change.
inline void append_s_curve(double v0, double v1, double A, double J, double& t, double& s,
                           std::vector<ProfilePiece<double>>& out) {
  const double dv = std::fabs(v1 - v0);
  if (!(dv > 0)) return;
  const double sign = v1 > v0 ? 1.0 : -1.0;
  const double peak = dv >= A * A / J ? A : std::sqrt(J * dv);
  const double tj = peak / J;                             // each jerk phase [s]
  const double tc = std::max(dv / peak - peak / J, 0.0);  // at the peak acceleration [s]
  const double ramp = 0.5 * J * tj * tj;                  // speed gained in one jerk phase
  const double a = sign * peak;
  // Jerk phase in: from zero acceleration to the peak.
  out.push_back({t, s, v0, 0.0, sign * J});
  s += tj * (v0 + sign * J * tj * tj / 6);
  t += tj;
  const double vb = v0 + sign * ramp;
  if (tc > 0) {  // constant acceleration
    out.push_back({t, s, vb, a, 0.0});
    s += tc * (vb + a * tc / 2);
    t += tc;
  }
  // Jerk phase out: back to zero acceleration, ending at v1.
  const double vc = v1 - sign * ramp;
  out.push_back({t, s, vc, a, -sign * J});
  s += tj * (vc + tj * (a / 2 - sign * J * tj / 6));
  t += tj;
}

}  // namespace steadyfeed
