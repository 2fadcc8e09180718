#pragma once
// Joint-limit feasibility of a path and the fastest constant speed a machine can hold on it
// (MATH section 6). Planning time: allocates and throws steadyfeed::Error on bad input.
// Templated on the kinematics type K (see kinematics.hpp); no virtual calls.
//
// Sampling. Every function here evaluates the same samples, built by path_samples():
//  - lines at both ends and at interior points at most ScanSettings::line_spacing apart. On a line
//    t is constant and k = 0; J_i t and G_i change only with the position, on the scale of the
//    machine (arm length, tower radius: about 100 mm on a delta), so 0.5 mm spacing resolves them;
//  - blends at blend_samples + 1 points uniform in u (an even count, so u = 1/2 is one of them),
//    then, for every scanned quantity (curvature, |J_i t|, |G_i| of each joint), a search for its
//    maximum (Brent's method, refine_maximum()) in the bracket of the two grid neighbours of its
//    largest grid value.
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
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/speed_policy.hpp"

namespace steadyfeed {

// Machine limits checked by the scan. +infinity means "no limit" for any field.
struct MachineLimits {
  double max_joint_velocity = std::numeric_limits<double>::infinity();      // |qd_i| [mm/s]
  double max_joint_acceleration = std::numeric_limits<double>::infinity();  // |qdd_i| [mm/s^2]
  double max_acceleration = std::numeric_limits<double>::infinity();  // Cartesian tool [mm/s^2]
  double max_speed = std::numeric_limits<double>::infinity();         // Cartesian tool [mm/s]
};

// Throws Error(config) naming the first field that is not positive (NaN, zero or negative).
inline void validate(const MachineLimits& limits) {
  auto check = [](double v, const char* name, const char* unit) {
    if (!(v > 0))
      throw Error(ErrorKind::config, std::string("machine limit ") + name +
                                         " must be a positive number of " + unit +
                                         " (or +inf for no limit), got " + std::to_string(v));
  };
  check(limits.max_joint_velocity, "max_joint_velocity", "mm/s");
  check(limits.max_joint_acceleration, "max_joint_acceleration", "mm/s^2");
  check(limits.max_acceleration, "max_acceleration", "mm/s^2");
  check(limits.max_speed, "max_speed", "mm/s");
}

// Which limit a result is about [-].
enum class LimitKind : std::uint8_t {
  joint_velocity,      // |qd_i| <= max_joint_velocity
  joint_acceleration,  // |qdd_i| <= max_joint_acceleration
  tool_speed,          // path speed <= max_speed
  tool_acceleration,   // |v^2 k + a t| <= max_acceleration
};

// Identifier of a limit kind, as spelled in the enum; never null.
constexpr const char* to_string(LimitKind kind) noexcept {
  switch (kind) {
    case LimitKind::joint_velocity:
      return "joint_velocity";
    case LimitKind::joint_acceleration:
      return "joint_acceleration";
    case LimitKind::tool_speed:
      return "tool_speed";
    case LimitKind::tool_acceleration:
      return "tool_acceleration";
  }
  return "unknown";
}

// How densely the path is sampled [-].
struct ScanSettings {
  int blend_samples = 64;      // grid intervals per blend, rounded up to an even number >= 2 [-]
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

// The fastest constant speed and what stops it being higher.
struct MaxSpeedResult {
  double speed = std::numeric_limits<double>::infinity();  // largest feasible cruise [mm/s]
  LimitKind binding = LimitKind::tool_speed;               // the limit that binds [-]
  int joint = -1;      // joint of a joint limit, -1 for tool limits [-]
  PathLocation where;  // the binding sample [mm]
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

// A point (u, f(u)) of a function being maximised.
struct Probe {
  double u = 0;  // [-]
  double f = 0;  // value at u
};

// Most precise u the peak search aims for: 1e-7 of a blend's parameter range [-].
constexpr double refine_tolerance = 1e-7;

// The u of the maximum of f in [left.u, right.u], where mid is interior and f(mid) is at least
// f(left) and f(right): Brent's method (parabolic steps through the three best points, a
// golden-section step whenever a parabola would not shrink the bracket enough), with at most
// `max_evaluations` calls of f. It stops once u is known to refine_tolerance; a smooth peak
// takes a handful of calls where golden section alone needs 24 for the same bracket.
template <typename F>
double refine_maximum(const F& f, Probe left, Probe mid, Probe right, int max_evaluations) {
  constexpr double golden = 0.3819660112501051;  // (3 - sqrt 5) / 2
  double a = left.u, b = right.u;
  // x best so far, w second best, v the one before; the grid gives all three to start with.
  Probe x = mid, w = left.f >= right.f ? left : right, v = left.f >= right.f ? right : left;
  double step = 0, previous = b - a;  // the last step and the one before it
  for (int k = 0; k < max_evaluations; ++k) {
    const double m = 0.5 * (a + b);
    const double tol = refine_tolerance + 1e-12 * std::fabs(x.u);
    if (std::fabs(x.u - m) <= 2 * tol - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::fabs(previous) > tol) {
      // Vertex of the parabola through x, w, v, at x + p / q with q >= 0 (the vertex does not
      // depend on whether f or -f is fitted).
      const double r = (x.u - w.u) * (x.f - v.f);
      double q = (x.u - v.u) * (x.f - w.f);
      double p = (x.u - v.u) * q - (x.u - w.u) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::fabs(q);
      const double older = previous;
      previous = step;
      // Taken when it stays inside the bracket and moves less than half the step before last.
      if (std::fabs(p) < std::fabs(0.5 * q * older) && p > q * (a - x.u) && p < q * (b - x.u)) {
        step = p / q;
        const double to = x.u + step;
        if (to - a < 2 * tol || b - to < 2 * tol) step = m >= x.u ? tol : -tol;
        parabolic = true;
      }
    }
    if (!parabolic) {
      previous = x.u >= m ? a - x.u : b - x.u;
      step = golden * previous;
    }
    Probe p;
    p.u = std::fabs(step) >= tol ? x.u + step : x.u + (step > 0 ? tol : -tol);
    p.f = f(p.u);
    if (p.f >= x.f) {
      (p.u >= x.u ? a : b) = x.u;
      v = w;
      w = x;
      x = p;
    } else {
      (p.u < x.u ? a : b) = p.u;
      if (p.f >= w.f || w.u == x.u) {
        v = w;
        w = p;
      } else if (p.f >= v.f || v.u == x.u || v.u == w.u) {
        v = p;
      }
    }
  }
  return x.u;
}

// Appends the samples of blend segment i: an even uniform grid, then Brent's search for every
// scanned quantity's peak (refine_maximum()).
// `lengths` is scratch for the grid's arc lengths, which come from one sweep.
template <typename K>
void blend_samples(const Path& path, const K& kin, std::size_t i, const ScanSettings& scan,
                   std::vector<PathSample>& out, std::vector<double>& lengths) {
  const int n = std::max(2, scan.blend_samples + (scan.blend_samples % 2));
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
  for (int q = 0; q < refined_quantities; ++q) {
    std::size_t best = first;
    for (std::size_t j = first; j < grid_end; ++j) {
      if (refined_quantity(out[j], q) > refined_quantity(out[best], q)) best = j;
    }
    if (best == first || best + 1 == grid_end) continue;  // peak at an end: already sampled
    auto f = [&](double u) {
      PathSample p;
      return evaluate_sample(path, kin, i, u, p, false) ? refined_quantity(p, q) : 0.0;
    };
    const PathSample &left = out[best - 1], &mid = out[best], &right = out[best + 1];
    const double u = refine_maximum(
        f, {left.where.u, refined_quantity(left, q)}, {mid.where.u, refined_quantity(mid, q)},
        {right.where.u, refined_quantity(right, q)}, scan.refine_iterations);
    // Kept only when it beats the grid: a tie (the grid point at u = 1/2) stays exact.
    if (evaluate_sample(path, kin, i, u, sample) &&
        refined_quantity(sample, q) > refined_quantity(out[best], q))
      out.push_back(sample);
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

// Path speed and tangential acceleration of `profile` at arc length s [mm].
inline TrapezoidProfile<double>::State state_at_length(const TrapezoidProfile<double>& profile,
                                                       double s) {
  const double t1 = profile.cruise_begin(), t2 = profile.cruise_end();
  const double a1 = profile.acceleration(), a2 = profile.deceleration();
  const double s1 = 0.5 * a1 * t1 * t1, s2 = s1 + profile.peak_speed() * (t2 - t1);
  if (s <= 0) return {0, 0, a1};
  if (s >= profile.length()) return {profile.length(), 0, -a2};
  if (s < s1) return {s, std::sqrt(2 * a1 * s), a1};
  if (s <= s2) return {s, profile.peak_speed(), 0};
  return {s, std::sqrt(2 * a2 * (profile.length() - s)), -a2};
}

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

// The smallest bound over all limits at one sample; writes the binding limit and joint.
template <typename K>
double sample_bound(const PathSample& p, const MachineLimits& lim, double a, double ts,
                    double length, LimitKind& kind, int& joint) {
  double best = lim.max_speed;
  kind = LimitKind::tool_speed;
  joint = -1;
  const auto consider = [&](double v, LimitKind k, int j) {
    if (v < best) {
      best = v;
      kind = k;
      joint = j;
    }
  };
  RampReach ramps;
  const RampReach* reach = nullptr;
  if (a > 0) {
    ramps = ramp_reach(p.where.s, length, a, ts);
    reach = &ramps;
  }
  for (int i = 0; i < K::joint_count; ++i) {
    const double jt = std::fabs(p.jt(i)), g = std::fabs(p.g(i));
    // |w J t| <= v |J t| on ramps too: the cruise bound covers them.
    consider(ratio_or_inf(lim.max_joint_velocity, jt), LimitKind::joint_velocity, i);
    LimitBound b;
    b.cruise = std::sqrt(ratio_or_inf(lim.max_joint_acceleration, g));
    b.ramp_ok_at_zero = a * jt <= lim.max_joint_acceleration;
    // Without ramps (a = 0, the corner speeds) combined_bound() never reads b.ramp.
    b.ramp = a > 0 && b.ramp_ok_at_zero
                 ? std::sqrt(ratio_or_inf(lim.max_joint_acceleration - a * jt, g))
                 : 0.0;
    consider(combined_bound(b, reach), LimitKind::joint_acceleration, i);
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
  consider(combined_bound(b, reach), LimitKind::tool_acceleration, -1);
  return best;
}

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

inline void check_acceleration(double acceleration) {
  if (!(std::isfinite(acceleration) && acceleration >= 0))
    throw Error(
        ErrorKind::config,
        "ramp acceleration must be a non-negative number of mm/s^2 (0: ignore ramps), got " +
            std::to_string(acceleration));
}

}  // namespace detail

namespace detail {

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
                 : static_cast<std::size_t>(scan.blend_samples) + 2 + refined_quantities;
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

// A floor under sample_bound() at every sample path_samples() takes on blend i, for a machine
// whose joints are its axes: there |J_i t| = |t_i| <= 1 and |G_i| = |k_i| <= the blend's peak
// curvature, and the ramps pass no sample of the blend slower than at its ends (v_up grows with
// s, v_dn falls). 0 for rational blends, which are not bounded here.
inline double blend_floor(const Path& path, std::size_t i, const MachineLimits& lim, double a,
                          double ts) {
  const Segment<double>& seg = path.segment(i);
  if (seg.kind != SegmentKind::parabola) return 0;
  const double kappa = parabola_peak_curvature(seg);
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
// box, and a parabolic blend lies in the hull of its vertex and its two ends (both sampled), so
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
// Between samples the limits hold to the sampling resolution described at the top of this file.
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

// Splits a polyline [mm] at the given inner vertex indices into runs that each end at one of
// them and start again from it, so that build_paths() of each run stops exactly there. Throws
// Error(input) for an index that is not an inner vertex.
//
//   split_at_vertices({a, b, c, d}, {1})  ->  {{a, b}, {b, c, d}}
inline std::vector<std::vector<Eigen::Vector3d>> split_at_vertices(
    const std::vector<Eigen::Vector3d>& points, std::vector<std::size_t> vertices) {
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::vector<std::vector<Eigen::Vector3d>> runs;
  std::size_t from = 0;
  for (std::size_t v : vertices) {
    if (v == 0 || v + 1 >= points.size())
      throw Error(ErrorKind::input, "cannot stop at vertex " + std::to_string(v) +
                                        ": it is not an inner vertex of the " +
                                        std::to_string(points.size()) + " points");
    runs.emplace_back(points.begin() + static_cast<std::ptrdiff_t>(from),
                      points.begin() + static_cast<std::ptrdiff_t>(v) + 1);
    from = v;
  }
  runs.emplace_back(points.begin() + static_cast<std::ptrdiff_t>(from), points.end());
  return runs;
}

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
