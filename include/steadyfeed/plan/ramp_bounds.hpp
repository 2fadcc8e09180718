#pragma once
// One sample's bound on the cruise speed of a constant-speed run, for every machine limit, with
// the ramps of the run's trapezoid taken into account (MATH section 6; the rule is written out at
// max_constant_speed() in max_speed.hpp). Planning time.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/path_samples.hpp"

namespace steadyfeed {

namespace detail {

// b / x, +infinity when x is zero [-].
inline double ratio_or_inf(double b, double x) {
  return x > 0 ? b / x : std::numeric_limits<double>::infinity();
}

// One sample's bound on the cruise speed for one limit, with the ramp treatment of
// max_constant_speed(): `cruise` is the bound at constant speed, `ramp_ok_at_zero` says whether
// the ramp term alone keeps the limit, `ramp` is the largest ramp speed W that keeps it.
struct LimitBound {
  double cruise = std::numeric_limits<double>::infinity();
  bool ramp_ok_at_zero = true;
  double ramp = std::numeric_limits<double>::infinity();
};

// Where the ramps of a run of length L [mm] at ramp acceleration a > 0 [mm/s^2] and servo period
// ts [s] can reach the sample at arc length s (see max_constant_speed()); the same for every
// limit at that sample, so computed once per sample.
struct RampReach {
  double v_up = 0;  // the ramp-up reaches s when the cruise is above this, and passes at it [mm/s]
  double w_dn = 0;  // the ramp-down (softened by at most two periods) passes s below this [mm/s]
  double v_dn = 0;  // ... and reaches s when the cruise is above this [mm/s]
};

inline RampReach ramp_reach(double s, double length, double a, double ts) {
  const double d = std::max(length - s, 0.0);
  RampReach r;
  r.v_up = std::sqrt(2 * a * std::max(s, 0.0));
  r.w_dn = std::sqrt(2 * a * d);
  r.v_dn = 2 * d / (ts + std::sqrt(ts * ts + 2 * d / a));  // root of v^2/2a + v ts = d
  return r;
}

// Combines a LimitBound with where the ramps reach its sample (null: no ramps, a = 0).
inline double combined_bound(const LimitBound& b, const RampReach* reach) {
  double v = b.cruise;
  if (!reach) return v;
  const auto ramp_ok = [&](double w) { return b.ramp_ok_at_zero && w <= b.ramp; };
  if (!ramp_ok(reach->v_up)) v = std::min(v, reach->v_up);
  if (!ramp_ok(reach->w_dn))
    v = std::min(v, std::max(reach->v_dn, b.ramp_ok_at_zero ? b.ramp : 0.0));
  return v;
}

// The lowest of the speed bounds [mm/s] offered to it, with the limit and joint that set it.
struct LowestBound {
  double speed;                            // [mm/s]
  LimitKind kind = LimitKind::tool_speed;  // the limit that binds
  int joint = -1;                          // its joint, -1 for a tool limit [-]
  void consider(double v, LimitKind k, int j) {
    if (v < speed) {
      speed = v;
      kind = k;
      joint = j;
    }
  }
  // Writes the binding limit and joint; returns the bound [mm/s].
  double result(LimitKind& k, int& j) const {
    k = kind;
    j = joint;
    return speed;
  }
};

// The smallest bound over all limits at one sample; writes the binding limit and joint.
template <typename K>
double sample_bound(const PathSample& p, const MachineLimits& lim, double a, double ts,
                    double length, LimitKind& kind, int& joint) {
  LowestBound low{lim.max_speed};
  RampReach ramps;
  const RampReach* reach = nullptr;
  if (a > 0) {
    ramps = ramp_reach(p.where.s, length, a, ts);
    reach = &ramps;
  }
  for (int i = 0; i < K::joint_count; ++i) {
    const double jt = std::fabs(p.jt(i)), g = std::fabs(p.g(i));
    // |w J t| <= v |J t| on ramps too: the cruise bound covers them.
    low.consider(ratio_or_inf(lim.max_joint_velocity, jt), LimitKind::joint_velocity, i);
    LimitBound b;
    b.cruise = std::sqrt(ratio_or_inf(lim.max_joint_acceleration, g));
    b.ramp_ok_at_zero = a * jt <= lim.max_joint_acceleration;
    // Without ramps (a = 0, the corner speeds) combined_bound() never reads b.ramp.
    b.ramp = a > 0 && b.ramp_ok_at_zero
                 ? std::sqrt(ratio_or_inf(lim.max_joint_acceleration - a * jt, g))
                 : 0.0;
    low.consider(combined_bound(b, reach), LimitKind::joint_acceleration, i);
  }
  const double kappa = p.curvature.norm();
  LimitBound b;
  b.cruise = std::sqrt(ratio_or_inf(lim.max_acceleration, kappa));
  b.ramp_ok_at_zero = a <= lim.max_acceleration;
  // |w^2 k + a t| = sqrt(w^4 kappa^2 + a^2) since k is normal to t.
  b.ramp = a > 0 && b.ramp_ok_at_zero
               ? std::sqrt(ratio_or_inf(
                     std::sqrt((lim.max_acceleration - a) * (lim.max_acceleration + a)), kappa))
               : 0.0;
  low.consider(combined_bound(b, reach), LimitKind::tool_acceleration, -1);
  return low.result(kind, joint);
}

inline void check_acceleration(double acceleration) {
  if (!(std::isfinite(acceleration) && acceleration >= 0))
    throw Error(
        ErrorKind::config,
        "ramp acceleration must be a non-negative number of mm/s^2 (0: ignore ramps), got " +
            std::to_string(acceleration));
}

}  // namespace detail

}  // namespace steadyfeed
