#pragma once
// The fastest constant speed a machine can hold on a path, and the speed each corner blend allows
// by itself (MATH section 6). Planning time: allocates and throws steadyfeed::Error on bad input.
// Templated on the kinematics type K (see kinematics.hpp); no virtual calls.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/ramp_bounds.hpp"

namespace steadyfeed {

// The fastest constant speed and what stops it being higher.
struct MaxSpeedResult {
  double speed = std::numeric_limits<double>::infinity();  // largest feasible cruise [mm/s]
  LimitKind binding = LimitKind::tool_speed;               // the limit that binds [-]
  int joint = -1;      // joint of a joint limit, -1 for tool limits [-]
  PathLocation where;  // the binding sample [mm]
};

namespace detail {

template <typename K>
MaxSpeedResult max_speed_over(const PathSample* first, const PathSample* last,
                              const MachineLimits& limits, double acceleration, double ts,
                              double length) {
  MaxSpeedResult r;
  r.speed = limits.max_speed;
  if (first != last) r.where = first->where;
  for (const PathSample* it = first; it != last; ++it) {
    const PathSample& p = *it;
    LimitKind kind;
    int joint;
    const double v = sample_bound<K>(p, limits, acceleration, ts, length, kind, joint);
    if (v < r.speed) {
      r.speed = v;
      r.binding = kind;
      r.joint = joint;
      r.where = p.where;
    }
  }
  return r;
}

}  // namespace detail

// The largest cruise speed [mm/s] at which every limit holds at every sample of path_samples()
// (MATH section 6): v_max = min over samples and joints of min(qd_max/|J_i t|,
// sqrt(qdd_max/|G_i|)), with v <= max_speed and v^2 kappa <= max_acceleration.
//
// Ramps, with `acceleration` a > 0 [mm/s^2] (a = 0 ignores them: the plain formula above): for
// every cruise speed v up to the result, the run stepped with TrapezoidProfile(path.length(),
// {v, a, scan.servo_period}) keeps every limit at every sample, ramps included. At a sample at
// arc length s the ramp-up can only pass at speed sqrt(2 a s) with tangential acceleration a, and
// only when v^2/(2a) > s; the ramp-down (softened to a2 <= a by up to two periods) only where
// L - s < v^2/(2a) + v Ts, at a speed <= min(v, sqrt(2 a (L - s))). Where a ramp can reach, the
// bound also requires w^2 |G_i| + a |J_i t| <= qdd_max and sqrt(w^4 kappa^2 + a^2) <= a_max at
// those speeds w; where the ramp acceleration alone breaks a limit (a |J_i t| > qdd_max) the
// result is kept low enough that the ramp does not reach that sample. The cruise bound is applied
// at every sample (also where a ramp passes), which is safe and slightly conservative there.
// Between samples the limits hold to the sampling resolution described in path_samples.hpp.
// The result is 0 when even the ramp at the start breaks a limit. Throws Error(config) for bad
// limits or settings, Error(workspace) outside the workspace.
//
//   const MaxSpeedResult m = max_constant_speed(path, LinearDelta{}, limits, 1000.0);
//   std::printf("%.1f mm/s, bound by %s\n", m.speed, to_string(m.binding));
template <typename K>
MaxSpeedResult max_constant_speed(const Path& path, const K& kin, const MachineLimits& limits,
                                  double acceleration, const ScanSettings& scan = {}) {
  validate(limits);
  detail::check_acceleration(acceleration);
  const std::vector<PathSample> samples = path_samples(path, kin, scan);
  return detail::max_speed_over<K>(samples.data(), samples.data() + samples.size(), limits,
                                   acceleration, scan.servo_period, path.length());
}

// The constant speed a blend allows by itself.
struct CornerSpeed {
  std::size_t segment = 0;   // index of the blend segment [-]
  std::int32_t corner = -1;  // its corner record index (Segment::corner) [-]
  std::size_t vertex = 0;    // the polyline vertex it replaces (CornerReport::vertex) [-]
  MaxSpeedResult max;        // max constant speed over the blend's samples, ramps ignored [mm/s]
};

namespace detail {

template <typename K>
std::vector<CornerSpeed> corner_speeds_over(const Path& path,
                                            const std::vector<PathSample>& samples,
                                            const MachineLimits& limits, double ts) {
  std::vector<CornerSpeed> out;
  std::size_t j = 0;
  while (j < samples.size()) {
    std::size_t end = j;
    while (end < samples.size() && samples[end].where.segment == samples[j].where.segment) ++end;
    const Segment<double>& seg = path.segment(samples[j].where.segment);
    if (seg.kind != SegmentKind::line) {
      CornerSpeed c;
      c.segment = samples[j].where.segment;
      c.corner = seg.corner;
      if (seg.corner >= 0 && static_cast<std::size_t>(seg.corner) < path.corners().size())
        c.vertex = path.corners()[static_cast<std::size_t>(seg.corner)].vertex;
      c.max = max_speed_over<K>(samples.data() + j, samples.data() + end, limits, 0.0, ts,
                                path.length());
      out.push_back(c);
    }
    j = end;
  }
  return out;
}

inline void check_corner_floor(double min_corner_speed) {
  if (!(min_corner_speed >= 0) || !std::isfinite(min_corner_speed))
    throw Error(ErrorKind::config, "min_corner_speed must be a non-negative number of mm/s, got " +
                                       std::to_string(min_corner_speed));
}

inline std::vector<std::size_t> slow_vertices(const std::vector<CornerSpeed>& corners,
                                              double min_corner_speed) {
  std::vector<std::size_t> out;
  for (const CornerSpeed& c : corners) {
    if (c.max.speed < min_corner_speed) out.push_back(c.vertex);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace detail

// The max constant speed of every blend on its own samples (cruise formula, a = 0), in path
// order. Throws as max_constant_speed().
//
//   for (const CornerSpeed& c : corner_speeds(path, LinearDelta{}, limits)) use(c.max.speed);
template <typename K>
std::vector<CornerSpeed> corner_speeds(const Path& path, const K& kin, const MachineLimits& limits,
                                       const ScanSettings& scan = {}) {
  validate(limits);
  return detail::corner_speeds_over<K>(path, path_samples(path, kin, scan), limits,
                                       scan.servo_period);
}

// Polyline vertex indices (CornerReport::vertex) of the blends whose own max constant speed is
// below `min_corner_speed` [mm/s]: each such corner should become an exact stop (rebuild with
// split_at_vertices()). Sorted ascending. Throws Error(config) for a negative or NaN floor.
//
//   const auto stops = slow_corners(path, LinearDelta{}, limits, 1.0);
//   for (const auto& run : split_at_vertices(points, stops)) build_paths(run, settings);
template <typename K>
std::vector<std::size_t> slow_corners(const Path& path, const K& kin, const MachineLimits& limits,
                                      double min_corner_speed, const ScanSettings& scan = {}) {
  detail::check_corner_floor(min_corner_speed);
  return detail::slow_vertices(corner_speeds(path, kin, limits, scan), min_corner_speed);
}

}  // namespace steadyfeed
