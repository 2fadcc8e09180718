#pragma once
// The limit scan: the joint and tool speeds and accelerations of a run stepped with a trapezoid
// profile, at every sample of the path, against the machine limits (MATH section 6). Planning
// time: allocates and throws steadyfeed::Error on bad input. Templated on the kinematics type K
// (see kinematics.hpp); no virtual calls.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/path_samples.hpp"

namespace steadyfeed {

// Peaks of one joint over a scan.
struct JointPeak {
  double velocity = 0;           // largest |qd_i| [mm/s]
  PathLocation velocity_at;      // where it occurs [mm]
  double acceleration = 0;       // largest |qdd_i| [mm/s^2]
  PathLocation acceleration_at;  // where it occurs [mm]
};

// A limit exceeded somewhere: the worst sample of that limit (and joint).
struct Violation {
  LimitKind limit = LimitKind::joint_velocity;  // which limit [-]
  int joint = -1;                               // joint index, -1 for tool limits [-]
  double value = 0;                             // worst value, in the limit's unit [mm/s, mm/s^2]
  double limit_value = 0;                       // the limit [mm/s, mm/s^2]
  PathLocation where;                           // where the worst value occurs [mm]
};

// What scan() found.
struct FeasibilityReport {
  std::array<JointPeak, 3> joints;    // per joint peaks, joints in K's order [mm/s, mm/s^2]
  double peak_tool_speed = 0;         // largest path speed [mm/s]
  double peak_tool_acceleration = 0;  // largest |v^2 k + a t| [mm/s^2]
  PathLocation tool_acceleration_at;  // where it occurs [mm]
  std::vector<Violation> violations;  // one per violated (limit, joint), worst location
  std::size_t samples = 0;            // number of samples evaluated [-]
  bool feasible = true;               // no violations [-]
};

namespace detail {

// Path speed and tangential acceleration of `profile` at arc length s [mm]: the profile's own
// time law, read by arc length. The phases end where the profile says they do (its s at the end
// of the ramp-up and at the start of the ramp-down); inside a ramp at constant acceleration,
// v^2 = 2 a (distance from the ramp's rest end).
inline TrapezoidProfile<double>::State state_at_length(const TrapezoidProfile<double>& profile,
                                                       double s) {
  const double a1 = profile.acceleration(), a2 = profile.deceleration();
  const double s1 = profile.at(profile.cruise_begin()).s, s2 = profile.at(profile.cruise_end()).s;
  if (s <= 0) return {0, 0, a1};
  if (s >= profile.length()) return {profile.length(), 0, -a2};
  if (s < s1) return {s, std::sqrt(2 * a1 * s), a1};
  if (s <= s2) return {s, profile.peak_speed(), 0};
  return {s, std::sqrt(2 * a2 * (profile.length() - s)), -a2};
}

}  // namespace detail

// Relative excess over a limit that scan() still accepts, so that a run at exactly
// max_constant_speed() is not reported for rounding [-].
constexpr double limit_tolerance = 1e-9;

// Scans a run stepped with `motion` (speed, ramp acceleration, servo period) for `limits`: at
// every sample of path_samples() the state (v, a_t) of TrapezoidProfile(path.length(), motion)
// at that arc length gives qd_i = v J_i t, qdd_i = v^2 G_i + a_t J_i t and the tool acceleration
// |v^2 k + a_t t| (with scan.ramps false: v = cruise speed and a_t = 0 everywhere). A value
// counts as a violation above limit * (1 + limit_tolerance). Throws
// Error(config) for bad settings or limits, Error(workspace) outside the workspace.
//
//   const FeasibilityReport r = scan(path, LinearDelta{}, {5.0, 100.0, 1e-3}, limits);
//   if (!r.feasible) report(r.violations);
template <typename K>
FeasibilityReport scan(const Path& path, const K& kin, const MotionSettings& motion,
                       const MachineLimits& limits, const ScanSettings& settings = {}) {
  validate(motion);
  validate(limits);
  const std::vector<PathSample> samples = path_samples(path, kin, settings);
  const TrapezoidProfile<double> profile(path.length(), motion);
  FeasibilityReport r;
  r.samples = samples.size();
  // Worst sample per (limit, joint): slots 0-2 joint velocity, 3-5 joint acceleration,
  // 6 tool speed, 7 tool acceleration.
  std::array<Violation, 8> worst{};
  std::array<bool, 8> violated{};
  const auto record = [&](std::size_t slot, LimitKind kind, int joint, double value, double limit,
                          const PathLocation& where) {
    if (!(value > limit * (1 + limit_tolerance))) return;
    if (!violated[slot] || value > worst[slot].value)
      worst[slot] = {kind, joint, value, limit, where};
    violated[slot] = true;
  };
  for (const PathSample& p : samples) {
    double v = profile.peak_speed(), a = 0;
    if (settings.ramps) {
      const auto st = detail::state_at_length(profile, p.where.s);
      v = st.v;
      a = st.a;
    }
    for (int i = 0; i < K::joint_count; ++i) {
      const double qd = std::fabs(v * p.jt(i));
      const double qdd = std::fabs(v * v * p.g(i) + a * p.jt(i));
      JointPeak& peak = r.joints[static_cast<std::size_t>(i)];
      if (qd > peak.velocity) peak.velocity = qd, peak.velocity_at = p.where;
      if (qdd > peak.acceleration) peak.acceleration = qdd, peak.acceleration_at = p.where;
      record(static_cast<std::size_t>(i), LimitKind::joint_velocity, i, qd,
             limits.max_joint_velocity, p.where);
      record(static_cast<std::size_t>(3 + i), LimitKind::joint_acceleration, i, qdd,
             limits.max_joint_acceleration, p.where);
    }
    const double tool = (v * v * p.curvature + a * p.tangent).norm();
    if (tool > r.peak_tool_acceleration)
      r.peak_tool_acceleration = tool, r.tool_acceleration_at = p.where;
    r.peak_tool_speed = std::max(r.peak_tool_speed, v);
    record(6, LimitKind::tool_speed, -1, v, limits.max_speed, p.where);
    record(7, LimitKind::tool_acceleration, -1, tool, limits.max_acceleration, p.where);
  }
  for (std::size_t k = 0; k < worst.size(); ++k) {
    if (violated[k]) r.violations.push_back(worst[k]);
  }
  r.feasible = r.violations.empty();
  return r;
}

}  // namespace steadyfeed
