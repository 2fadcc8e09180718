// One sample's speed bound with the run's ramps (ramp_bounds.hpp): where the ramps reach a
// sample in closed form, and the bound against a brute-force walk over cruise speeds that
// applies the trapezoid's speed and acceleration at the sample directly.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/plan/ramp_bounds.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

TEST(RampBounds, ReachHasItsClosedForms) {
  const double a = 600, ts = 1e-3, length = 50;
  for (const double s : {0.0, 0.3, 7.0, 25.0, 49.9, 50.0}) {
    const detail::RampReach r = detail::ramp_reach(s, length, a, ts);
    EXPECT_NEAR(r.v_up * r.v_up, 2 * a * s, 1e-9 * (1 + s));
    EXPECT_NEAR(r.w_dn * r.w_dn, 2 * a * (length - s), 1e-9 * (1 + length - s));
    // v_dn covers the distance left with the braking distance plus one period at that speed.
    EXPECT_NEAR(r.v_dn * r.v_dn / (2 * a) + r.v_dn * ts, length - s, 1e-9) << s;
    EXPECT_LE(r.v_dn, r.w_dn);
  }
  // Outside the run the reach is clamped, never NaN.
  const detail::RampReach before = detail::ramp_reach(-1.0, length, a, ts);
  const detail::RampReach after = detail::ramp_reach(length + 1, length, a, ts);
  EXPECT_EQ(before.v_up, 0.0);
  EXPECT_EQ(after.w_dn, 0.0);
  EXPECT_EQ(after.v_dn, 0.0);
}

// The sample of a run of `length` at arc length s, on a path turning with curvature `kappa`
// [1/mm] and, per joint, J_i t = jt and G_i = g.
PathSample sample_at(double s, double kappa, double jt, double g) {
  PathSample p;
  p.where.s = s;
  p.tangent = Eigen::Vector3d(1, 0, 0);
  p.curvature = Eigen::Vector3d(0, kappa, 0);
  p.jt = Eigen::Vector3d::Constant(jt);
  p.g = Eigen::Vector3d::Constant(g);
  return p;
}

// Whether a trapezoid with cruise V, ramps at a and no servo rounding keeps the limits at the
// sample: its speed and tangential acceleration there, from the trapezoid itself.
bool keeps_limits(const PathSample& p, const MachineLimits& lim, double a, double length,
                  double V) {
  const double s = p.where.s, ramp = a > 0 ? V * V / (2 * a) : 0.0;
  double w = V, at = 0;
  if (a == 0) {
    // constant speed
  } else if (s < ramp && s < length / 2) {
    w = std::sqrt(2 * a * s), at = a;
  } else if (length - s < ramp) {
    w = std::sqrt(2 * a * (length - s)), at = a;
  }
  const double kappa = p.curvature.norm();
  if (std::sqrt(std::pow(w * w * kappa, 2) + at * at) > lim.max_acceleration) return false;
  for (int i = 0; i < 3; ++i) {
    if (w * std::fabs(p.jt(i)) > lim.max_joint_velocity) return false;
    if (w * w * std::fabs(p.g(i)) + at * std::fabs(p.jt(i)) > lim.max_joint_acceleration)
      return false;
  }
  return w <= lim.max_speed;
}

// The largest cruise speed such that every slower cruise keeps the limits at the sample, by
// walking up [mm/s]. The bound must hold for the sample at cruise too, whether or not this
// run's ramps let the cruise reach it there (a = 0 below: constant speed everywhere), since the
// run's profile is not the bound's to choose.
double walked_bound(const PathSample& p, const MachineLimits& lim, double a, double length) {
  constexpr double step = 1e-3;
  double V = 0;
  while (V < 1000 && keeps_limits(p, lim, a, length, V + step) &&
         keeps_limits(p, lim, 0.0, length, V + step))
    V += step;
  return V;
}

TEST(RampBounds, SampleBoundEqualsABruteForceWalkOverCruiseSpeeds) {
  const double a = 600, length = 60, ts = 1e-9;  // ts ~ 0: no servo rounding of the ramp-down
  const MachineLimits tool{inf, inf, 1000, inf}, joints{150, 2000, inf, inf};
  int ramp_binds = 0;  // cases where the ramps lower the bound below the constant-speed one
  for (const MachineLimits& lim : {tool, joints}) {
    for (const double s : {0.5, 1.5, 5.0, 7.0, 12.0, 24.0, 30.0, 36.0, 52.0, 58.5, 59.5}) {
      for (const double kappa : {0.02, 0.1, 0.5}) {
        const PathSample p = sample_at(s, kappa, 0.8, 0.7 * kappa);
        LimitKind kind;
        int joint;
        const double bound = detail::sample_bound<Cartesian>(p, lim, a, ts, length, kind, joint);
        const double walked = walked_bound(p, lim, a, length);
        // Where the ramps would meet before the bound (a triangle), the bound assumes each ramp
        // could run on to the sample and may lie below the walk; it must never lie above it.
        if (walked * walked / a <= length) {
          EXPECT_NEAR(bound, walked, 2e-3) << "s " << s << " kappa " << kappa;
        } else {
          EXPECT_LE(bound, walked + 2e-3) << "s " << s << " kappa " << kappa;
        }
        EXPECT_TRUE(std::isfinite(bound));
        if (walked < walked_bound(p, lim, 0.0, length) - 0.01) ++ramp_binds;
      }
    }
  }
  EXPECT_GE(ramp_binds, 4) << "the cases must exercise the ramp rule, not only the cruise bound";
}

TEST(RampBounds, BadRampAccelerationIsRefused) {
  for (const double bad : {-1.0, std::nan(""), inf}) {
    try {
      detail::check_acceleration(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::config);
      EXPECT_NE(std::string(e.what()).find("ramp acceleration"), std::string::npos);
    }
  }
  EXPECT_NO_THROW(detail::check_acceleration(0.0));
}

}  // namespace
