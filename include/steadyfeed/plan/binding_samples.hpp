#pragma once
// The samples that can bind the constant speed of a run on a machine whose joints are its axes,
// so that choose_speed() (speed_choice.hpp) need not sample the gentle blends at all. Planning
// time: allocates and throws steadyfeed::Error on bad input.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/ramp_bounds.hpp"

namespace steadyfeed {

namespace detail {

// True for kinematics whose joints are the axes themselves (K::joints_are_axes).
template <typename K, typename = void>
struct axis_joints : std::false_type {};
template <typename K>
struct axis_joints<K, std::enable_if_t<K::joints_are_axes>> : std::true_type {};

// Largest curvature of parabolic blend `seg` over u in [0, 1] [1/mm]: |b' x b''| / |b'|^3, where
// b' x b'' is constant and |b'| is smallest at the vertex of the quadratic |b'|^2 (infinity at
// a cusp).
inline double parabola_peak_curvature(const Segment<double>& seg) {
  const Eigen::Vector3d a = -seg.e0(), c = seg.e0() + seg.e2();  // b'(u) = 2 (a + u c)
  const double c2 = c.squaredNorm();
  const double u = c2 > 0 ? std::clamp(-a.dot(c) / c2, 0.0, 1.0) : 0.0;
  const double m = (a + u * c).norm();
  return m > 0 ? a.cross(c).norm() / (2 * m * m * m) : std::numeric_limits<double>::infinity();
}

// Largest curvature of G2 blend `seg` [1/mm]: g2_peak_curvature() at its size |e0| and turning
// angle, the blend's middle (docs/math.md); infinity for unequal legs, which the builder never
// makes and the closed form does not cover.
inline double g2_blend_peak_curvature(const Segment<double>& seg) {
  const Eigen::Vector3d e0 = seg.e0(), e2 = seg.e2();
  const double delta = e0.norm();
  if (!(std::fabs(e2.norm() - delta) <= 1e-12 * delta) || !(delta > 0))
    return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d_in = -e0 / delta, d_out = e2 / e2.norm();
  return g2_peak_curvature(delta, std::atan2(d_in.cross(d_out).norm(), d_in.dot(d_out)));
}

// A floor under sample_bound() at every sample path_samples() takes on blend i, for a machine
// whose joints are its axes: there |J_i t| = |t_i| <= 1 and |G_i| = |k_i| <= the blend's peak
// curvature, and the ramps pass no sample of the blend slower than at its ends (v_up grows with
// s, v_dn falls). 0 for rational blends, which are not bounded here.
inline double blend_floor(const Path& path, std::size_t i, const MachineLimits& lim, double a,
                          double ts) {
  const Segment<double>& seg = path.segment(i);
  if (seg.kind != SegmentKind::parabola && seg.kind != SegmentKind::g2) return 0;
  const double kappa =
      seg.kind == SegmentKind::g2 ? g2_blend_peak_curvature(seg) : parabola_peak_curvature(seg);
  double v = std::min({lim.max_speed, lim.max_joint_velocity,
                       std::sqrt(ratio_or_inf(lim.max_joint_acceleration, kappa)),
                       std::sqrt(ratio_or_inf(lim.max_acceleration, kappa))});
  if (a > 0) {
    v = std::min({v, ramp_reach(seg.start, path.length(), a, ts).v_up,
                  ramp_reach(seg.start + seg.length, path.length(), a, ts).v_dn});
  }
  return v;
}

// Relative margin by which a blend's floor must clear the bound met elsewhere before the blend
// is left out: far above the rounding of the floor and of the samples' own bounds [-].
constexpr double floor_margin = 1e-9;

// The samples of path_samples() that max_speed_over() needs to return exactly what it returns
// over all of them, for ramp acceleration a [mm/s^2]. A machine whose joints are its axes first
// takes the bound B over the lines' samples and the blends' ends and middles (grid points
// of every blend); a blend whose floor is above B (1 + floor_margin) holds no sample at or
// below the smallest bound, nor the first one attaining it, and is left out: most blends of a
// slicer's program are far gentler than the sharpest corner of their run. Other machines get
// every sample. Nothing outside the workspace goes unseen: joints that are the axes travel in a
// box, and a parabolic or G2 blend lies in the hull of its vertex and its two ends (both
// sampled: every control point of either lies in that triangle), so
// a blend is left out only when its vertex is inside the box too.
template <typename K>
std::vector<PathSample> bound_samples(const Path& path, const K& kin, const ScanSettings& scan,
                                      const MachineLimits& lim, double a) {
  if constexpr (!axis_joints<K>::value) {
    return path_samples(path, kin, scan);
  } else {
    check_scannable(path, scan);
    const double ts = scan.servo_period, length = path.length();
    double bound = lim.max_speed;
    PathSample sample;
    LimitKind kind;
    int joint;
    const auto meet = [&](std::size_t i, double u) {
      if (evaluate_sample(path, kin, i, u, sample))
        bound = std::min(bound, sample_bound<K>(sample, lim, a, ts, length, kind, joint));
    };
    for (std::size_t i = 0; i < path.size(); ++i) {
      const Segment<double>& seg = path.segment(i);
      if (!(seg.length > 0)) continue;
      if (seg.kind == SegmentKind::line) {
        const int n = line_intervals(seg, scan);
        for (int j = 0; j <= n; ++j) meet(i, static_cast<double>(j) / n);
      } else {
        for (const double u : {0.0, 0.5, 1.0}) meet(i, u);
      }
    }
    std::vector<bool> keep(path.size(), true);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const Segment<double>& seg = path.segment(i);
      keep[i] = seg.kind == SegmentKind::line ||
                !(blend_floor(path, i, lim, a, ts) > bound * (1 + floor_margin) &&
                  kin.workspace(seg.p1).status == KinematicsStatus::ok);
    }
    return samples_where(path, kin, scan, [&](std::size_t i) { return keep[i]; });
  }
}

}  // namespace detail

}  // namespace steadyfeed
