#pragma once
// The cruise speed of a constant-speed run: the one requested, or the fastest the machine limits
// allow, and the slow corners that should become exact stops (MATH section 6). Planning time:
// allocates and throws steadyfeed::Error on bad input. Templated on the kinematics type K (see
// kinematics.hpp); no virtual calls.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/binding_samples.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/ramp_bounds.hpp"
#include "steadyfeed/plan/speed_policy.hpp"

namespace steadyfeed {

// What choose_speed() decided.
struct SpeedChoice {
  double speed = 0;         // cruise speed to use [mm/s]
  double acceleration = 0;  // ramp acceleration it was chosen for [mm/s^2]
  bool lowered = false;     // max_feasible: the requested speed was lowered [-]
  bool feasible = true;     // the speed used keeps every limit (fixed may report false) [-]
  MaxSpeedResult max;       // max constant speed with the slow corners left out [mm/s]
  std::vector<std::size_t> stop_vertices;  // slow corners that should become exact stops [-]
};

// Chooses the cruise speed [mm/s] for a run: `fixed` keeps `requested_speed` and reports whether
// it is feasible; `max_feasible` uses min(requested_speed, max constant speed). The blends whose
// own speed is below `min_corner_speed` [mm/s] (0 disables) are listed in stop_vertices and left
// out of the max constant speed, as the caller rebuilds the path with exact stops there (the
// speed of each rebuilt run can then be chosen again). Ramps as in max_constant_speed() with
// ramp `acceleration` [mm/s^2]. On a machine whose joints are its axes (Cartesian) the blends
// that cannot bind are not sampled at all (detail::bound_samples()), with the same result to the
// bit. Throws Error(config) for a bad request, limits or settings.
//
//   const SpeedChoice c = choose_speed(path, delta, limits, 40.0, 1000.0,
//                                      SpeedPolicy::max_feasible, 1.0);
template <typename K>
SpeedChoice choose_speed(const Path& path, const K& kin, const MachineLimits& limits,
                         double requested_speed, double acceleration, SpeedPolicy policy,
                         double min_corner_speed, const ScanSettings& scan = {}) {
  if (!(std::isfinite(requested_speed) && requested_speed > 0))
    throw Error(ErrorKind::config, "requested speed must be a positive number of mm/s, got " +
                                       std::to_string(requested_speed));
  validate(limits);
  detail::check_acceleration(acceleration);
  SpeedChoice c;
  c.acceleration = acceleration;
  detail::check_corner_floor(min_corner_speed);
  std::vector<PathSample> samples = detail::bound_samples(path, kin, scan, limits, acceleration);
  c.max = detail::max_speed_over<K>(samples.data(), samples.data() + samples.size(), limits,
                                    acceleration, scan.servo_period, path.length());
  // A blend's own speed (cruise bound over its samples) is at least the bound with ramps over
  // the same samples, so at least c.max: when c.max reaches the floor no corner is slow, and
  // the corner speeds need not be computed at all (the usual case).
  if (!(c.max.speed >= min_corner_speed)) {
    samples = path_samples(path, kin, scan);
    c.stop_vertices = detail::slow_vertices(
        detail::corner_speeds_over<K>(path, samples, limits, scan.servo_period), min_corner_speed);
  }
  if (!c.stop_vertices.empty()) {
    const auto is_stop = [&](const PathSample& p) {
      if (p.where.corner < 0) return false;
      const std::size_t v = path.corners()[static_cast<std::size_t>(p.where.corner)].vertex;
      return std::binary_search(c.stop_vertices.begin(), c.stop_vertices.end(), v);
    };
    samples.erase(std::remove_if(samples.begin(), samples.end(), is_stop), samples.end());
    c.max = detail::max_speed_over<K>(samples.data(), samples.data() + samples.size(), limits,
                                      acceleration, scan.servo_period, path.length());
  }
  if (policy == SpeedPolicy::max_feasible) {
    c.speed = std::min(requested_speed, c.max.speed);
    c.lowered = c.speed < requested_speed;
  } else {
    c.speed = requested_speed;
  }
  c.feasible = c.speed <= c.max.speed && c.speed > 0;
  return c;
}

}  // namespace steadyfeed
