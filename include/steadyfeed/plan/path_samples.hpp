#pragma once
// The samples of a path at which its joint limits are checked (MATH section 6), with the
// geometry and kinematic terms of each. Planning time: allocates and throws steadyfeed::Error on
// bad input. Templated on the kinematics type K (see kinematics.hpp); no virtual calls.
//
// Sampling. The limit scan and the speed bounds all evaluate the same samples, path_samples():
//  - lines at both ends and at interior points at most ScanSettings::line_spacing apart. On a line
//    t is constant and k = 0; J_i t and G_i change only with the position, on the scale of the
//    machine (arm length, tower radius: about 100 mm on a delta), so 0.5 mm spacing resolves them;
//  - blends at n + 1 points uniform in u, n = blend_intervals() <= blend_samples (an even count,
//    so u = 1/2 is one of them),
//    then, for every scanned quantity (curvature, |J_i t|, |G_i| of each joint), a search for its
//    maximum (Brent's method, refine_maximum()) in the bracket of the two grid neighbours of its
//    largest grid value; but not for the curvature of a parabola or G2 blend, whose peak is the
//    grid point u = 1/2 itself (curvature_peaks_at_middle()).
//    Why the peak cannot be missed: for the symmetric blends the path builder makes, |b'(u)|^2 is
//    a quadratic in u, smallest at u = 1/2, and |b' x b''| is constant for a parabola, so the
//    curvature is unimodal with its peak at u = 1/2, which is a grid point. The joint terms are
//    the curvature times factors that vary on the machine's scale, far larger than a blend, so
//    their peaks lie within one grid step of the curvature peak; even when a peak is narrower than
//    a grid step (turning angles near the reversal threshold) the grid point nearest it holds the
//    largest grid value and the bracket around it contains the peak, which the search then finds
//    to about 2e-7 in u (refine_tolerance), in 3 to 8 evaluations on smooth peaks. Near a smooth
//    maximum the value's error is quadratic in that distance: even the narrowest peak, about 0.04
//    wide in u at the reversal threshold, is then known to 1e-10 relative, inside limit_tolerance.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/brent.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

// How densely the path is sampled [-].
struct ScanSettings {
  int blend_samples = 64;      // most grid intervals per blend (blend_intervals()), even >= 2 [-]
  double line_spacing = 0.5;   // largest distance between samples on a line [mm], > 0
  int refine_iterations = 40;  // most evaluations per blend peak search [-], >= 0
  bool ramps = true;           // scan(): false evaluates every sample at cruise, a_t = 0 [-]
  double servo_period = 1e-3;  // max_constant_speed(): Ts of the profile, for its ramp margin [s]
};

// A place on the path.
struct PathLocation {
  std::size_t segment = 0;   // segment index [-]
  std::int32_t corner = -1;  // Segment::corner: corner record, -1 on lines [-]
  double u = 0;              // parameter within the segment [-]
  double s = 0;              // arc length from the run's start [mm]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // tool position [mm]
};

// One sample of the path with its geometry and kinematic terms (MATH section 6).
struct PathSample {
  PathLocation where;                                   // location [mm]
  Eigen::Vector3d tangent = Eigen::Vector3d::Zero();    // unit tangent t [-]
  Eigen::Vector3d curvature = Eigen::Vector3d::Zero();  // curvature vector k [1/mm]
  Eigen::Vector3d jt = Eigen::Vector3d::Zero();         // J_i t per joint [-]
  Eigen::Vector3d g = Eigen::Vector3d::Zero();          // G_i(p, t, k) per joint [1/mm]
};

namespace detail {

// Position, unit tangent and curvature vector at u of segment i; false at a zero-speed point.
// `with_length` false leaves where.s unset, for the peak searches that compare only the
// scanned quantities and for the blend grid, whose lengths come from one sweep (the arc length
// is the costly part of a sample).
template <typename K>
bool evaluate_sample(const Path& path, const K& kin, std::size_t i, double u, PathSample& out,
                     bool with_length = true) {
  const Segment<double>& seg = path.segment(i);
  const auto jet = seg.jet(u);
  const double speed = jet.first.norm();
  if (!(speed > 0)) return false;
  out.where.segment = i;
  out.where.corner = seg.corner;
  out.where.u = u;
  out.where.s = with_length ? seg.start + path.arc_length(i, u) : 0.0;
  out.where.position = jet.point;
  out.tangent = jet.first / speed;
  out.curvature = (jet.second - jet.second.dot(out.tangent) * out.tangent) / (speed * speed);
  const KinematicsStatus status =
      kin.tangent_terms(out.where.position, out.tangent, out.curvature, out.jt, out.g);
  if (status != KinematicsStatus::ok) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "path point at s = %.6g mm (segment %zu, u = %.6g) at (%.6g, %.6g, %.6g) mm is "
                  "outside the workspace: ",
                  with_length ? out.where.s : seg.start + path.arc_length(i, u), i, u,
                  jet.point.x(), jet.point.y(), jet.point.z());
    throw Error(ErrorKind::workspace,
                std::string(text) + to_string(status) + " (" + describe(status) + ")");
  }
  return true;
}

// The scanned quantities of a sample that blends are refined for: curvature, |J_i t|, |G_i|.
constexpr int refined_quantities = 7;
inline double refined_quantity(const PathSample& s, int q) {
  if (q == 0) return s.curvature.norm();
  if (q <= 3) return std::fabs(s.jt(q - 1));
  return std::fabs(s.g(q - 4));
}

// Grid intervals of a blend's samples: scan.blend_samples (rounded up to even), fewer on a
// parabola whose curvature peak is wide. Why that is safe: a parabola's |b' x b''| is constant
// and |b'(u)|^2 / 4 = |a + u (b - a)|^2 (a, b its edge vectors) grows from its minimum Q by Q
// again at w = sqrt(Q) / |b - a| either side, so its curvature, and the joint terms that follow
// it, fall to a third of their peak there. A grid step of at most w / 4 puts several points on
// the peak (the full grid's 1/64 is 0.7 w at the reversal threshold, where w is about 0.022), so
// the bracket of the largest grid value holds the peak as on the full grid; the peak's value
// comes from the search. A gentle corner (w = 1/2 at 90 degrees, 32 on a helix of 200 vertices
// a turn) needs only the floor of 16: a quarter of the samples, the costliest part of planning.
constexpr int min_blend_intervals = 16;
inline int blend_intervals(const Segment<double>& seg, const ScanSettings& scan) {
  const int full = std::max(2, scan.blend_samples + (scan.blend_samples % 2));
  if (seg.kind != SegmentKind::parabola || full <= min_blend_intervals) return full;
  const Eigen::Vector3d a = seg.p1 - seg.p0, d = (seg.p2 - seg.p1) - a;
  const double dd = d.squaredNorm(), ad = a.dot(d);
  if (!(dd > 0)) return min_blend_intervals;  // a straight "blend": no peak
  const double q = std::max(a.squaredNorm() - ad * ad / dd, 0.0);
  const double w = std::sqrt(q / dd);
  if (!(w * full > 4)) return full;  // a step of 1/full is wider than w / 4, or w is NaN
  const int n = static_cast<int>(std::ceil(4 / w));
  return std::clamp(n + (n % 2), min_blend_intervals, full);
}

// True when the curvature of blend `seg` peaks at u = 1/2, a point of every blend grid (its
// count of intervals is even): a parabola or G2 blend with legs of equal length, as the path
// builder makes them. The curvature is then symmetric about u = 1/2, and unimodal: a parabola's
// |b' x b''| is constant and |b'| smallest at 1/2; a G2 blend's peak stays at 1/2 for every
// turning angle (g2_inner, docs/math.md). Not rational blends, whose curvature has two peaks
// off the middle when the weight is small.
inline bool curvature_peaks_at_middle(const Segment<double>& seg) {
  if (seg.kind != SegmentKind::parabola && seg.kind != SegmentKind::g2) return false;
  return equal_leg_lengths(seg.e0().squaredNorm(), seg.e2().squaredNorm());
}

// Appends the samples of blend segment i: an even uniform grid (blend_intervals()), then
// Brent's search for every scanned quantity's peak (refine_maximum()) but the curvature's where
// the grid holds it (curvature_peaks_at_middle()).
// `lengths` is scratch for the grid's arc lengths, which come from one sweep.
template <typename K>
void blend_samples(const Path& path, const K& kin, std::size_t i, const ScanSettings& scan,
                   std::vector<PathSample>& out, std::vector<double>& lengths) {
  const int n = blend_intervals(path.segment(i), scan);
  const std::size_t first = out.size();
  lengths.resize(static_cast<std::size_t>(n) + 1);
  path.grid_arc_lengths(i, n, lengths.data());
  const double start = path.segment(i).start;
  PathSample sample;
  for (int j = 0; j <= n; ++j) {
    if (evaluate_sample(path, kin, i, static_cast<double>(j) / n, sample, false)) {
      sample.where.s = start + lengths[static_cast<std::size_t>(j)];
      out.push_back(sample);
    }
  }
  const std::size_t grid_end = out.size();
  if (grid_end - first < 3) return;
  const bool curvature_peak_sampled = curvature_peaks_at_middle(path.segment(i));
  for (int q = 0; q < refined_quantities; ++q) {
    std::size_t best = first;
    for (std::size_t j = first; j < grid_end; ++j) {
      if (refined_quantity(out[j], q) > refined_quantity(out[best], q)) best = j;
    }
    if (best == first || best + 1 == grid_end) continue;  // peak at an end: already sampled
    // The grid's u = 1/2 is the peak itself; a search would only find ties of rounding.
    if (q == 0 && curvature_peak_sampled && out[best].where.u == 0.5) continue;
    auto f = [&](double u) {
      PathSample p;
      return evaluate_sample(path, kin, i, u, p, false) ? refined_quantity(p, q) : 0.0;
    };
    const PathSample &left = out[best - 1], &mid = out[best], &right = out[best + 1];
    const double u = refine_maximum(
        f, {left.where.u, refined_quantity(left, q)}, {mid.where.u, refined_quantity(mid, q)},
        {right.where.u, refined_quantity(right, q)}, scan.refine_iterations);
    // Kept only when it beats the grid: a tie (the grid point at u = 1/2) stays exact. Its arc
    // length, a quadrature, only then.
    if (evaluate_sample(path, kin, i, u, sample, false) &&
        refined_quantity(sample, q) > refined_quantity(out[best], q)) {
      sample.where.s = start + path.arc_length(i, u);
      out.push_back(sample);
    }
  }
}

// blend_samples() in order of u: the grid is in order already, so only the few refined peaks
// after it move into place.
template <typename K>
void append_blend_samples(const Path& path, const K& kin, std::size_t i, const ScanSettings& scan,
                          std::vector<PathSample>& out, std::vector<double>& lengths) {
  const std::size_t first = out.size();
  blend_samples(path, kin, i, scan, out, lengths);
  const auto by_u = [](const PathSample& a, const PathSample& b) { return a.where.u < b.where.u; };
  const auto begin = out.begin() + static_cast<std::ptrdiff_t>(first);
  for (auto it = begin + 1; it < out.end(); ++it) {
    if (by_u(*it, *(it - 1))) std::rotate(std::upper_bound(begin, it, *it, by_u), it, it + 1);
  }
}

inline void check_scan_settings(const ScanSettings& scan) {
  if (!(scan.blend_samples >= 1))
    throw Error(ErrorKind::config,
                "scan blend_samples must be >= 1, got " + std::to_string(scan.blend_samples));
  if (!(std::isfinite(scan.line_spacing) && scan.line_spacing > 0))
    throw Error(ErrorKind::config, "scan line_spacing must be a positive number of mm, got " +
                                       std::to_string(scan.line_spacing));
  if (!(scan.refine_iterations >= 0))
    throw Error(ErrorKind::config, "scan refine_iterations must be >= 0, got " +
                                       std::to_string(scan.refine_iterations));
  if (!(std::isfinite(scan.servo_period) && scan.servo_period > 0))
    throw Error(ErrorKind::config, "scan servo_period must be a positive number of s, got " +
                                       std::to_string(scan.servo_period));
}

// Intervals of a line's samples: at most scan.line_spacing apart [-].
inline int line_intervals(const Segment<double>& seg, const ScanSettings& scan) {
  return std::max(1, static_cast<int>(std::ceil(seg.length / scan.line_spacing)));
}

// Throws as path_samples() does for bad settings or an empty path.
inline void check_scannable(const Path& path, const ScanSettings& scan) {
  check_scan_settings(scan);
  if (path.empty() || !(path.length() > 0))
    throw Error(ErrorKind::input, "cannot scan an empty path");
}

// The samples of path_samples() on the segments i for which keep(i) is true, in path order.
template <typename K, typename Keep>
std::vector<PathSample> samples_where(const Path& path, const K& kin, const ScanSettings& scan,
                                      const Keep& keep) {
  std::size_t count = 0;  // at most this many samples: one allocation
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Segment<double>& seg = path.segment(i);
    if (!(seg.length > 0) || !keep(i)) continue;
    count += seg.kind == SegmentKind::line
                 ? static_cast<std::size_t>(line_intervals(seg, scan)) + 1
                 : static_cast<std::size_t>(blend_intervals(seg, scan)) + 1 + refined_quantities;
  }
  std::vector<PathSample> out;
  out.reserve(count);
  std::vector<double> lengths;
  PathSample sample;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Segment<double>& seg = path.segment(i);
    if (!(seg.length > 0) || !keep(i)) continue;
    if (seg.kind == SegmentKind::line) {
      const int n = line_intervals(seg, scan);
      for (int j = 0; j <= n; ++j) {
        if (evaluate_sample(path, kin, i, static_cast<double>(j) / n, sample))
          out.push_back(sample);
      }
    } else {
      append_blend_samples(path, kin, i, scan, out, lengths);
    }
  }
  return out;
}

}  // namespace detail

// Every sample the scan and max_constant_speed() evaluate, in path order (increasing arc
// length; a segment's last sample and the next one's first are the same point). Throws
// Error(workspace) at a point the machine cannot reach, Error(config) for bad settings,
// Error(input) for an empty path.
//
//   const auto samples = path_samples(path, LinearDelta{});
template <typename K>
std::vector<PathSample> path_samples(const Path& path, const K& kin,
                                     const ScanSettings& scan = {}) {
  static_assert(is_kinematics_v<K>, "path_samples needs a kinematics type");
  static_assert(K::joint_count == 3, "the feasibility scan handles three joints");
  detail::check_scannable(path, scan);
  return detail::samples_where(path, kin, scan, [](std::size_t) { return true; });
}

}  // namespace steadyfeed
