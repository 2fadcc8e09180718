#pragma once
// The speed profile of one run that every machine limit allows at every sample of the path
// (docs/math.md, "Speed profile"): each stretch's cap starts at its requested feed, is lowered to
// the constant speed that its own samples allow (ramp_bounds.hpp, at zero tangential acceleration),
// and the planned profile (feed_planner.hpp) is then checked with the speed and tangential
// acceleration it actually has at every sample, transitions included; where a transition breaks a
// limit, that stretch's acceleration (or its cap) is lowered and the profile planned again.
// Planning time: allocates, throws Error. Templated on the kinematics K; no virtual calls.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "steadyfeed/plan/feed_planner.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/ramp_bounds.hpp"

namespace steadyfeed {

// What limits a stretch's speed.
struct StretchBinding {
  bool bound = false;  // the limits hold the cap below the requested feed [-]
  double speed = std::numeric_limits<double>::infinity();  // constant speed they allow [mm/s]
  LimitKind limit = LimitKind::tool_speed;                 // the limit that binds [-]
  int joint = -1;                                          // its joint, -1 for tool limits [-]
  double s = 0;                                            // arc length of the binding sample [mm]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // where [mm]
};

// The speed plan of a run.
struct RunSpeedPlan {
  PlannedProfile profile;                // what the stepper follows
  std::vector<SpeedStretch> stretches;   // caps and accelerations after the limits
  std::vector<double> requested;         // requested feed per stretch [mm/s]
  std::vector<double> begin;             // arc length where each stretch begins [mm]
  std::vector<StretchBinding> bindings;  // per stretch
  int rounds = 0;                        // profiles planned until every limit held [-]
};

// Share of each limit the planner uses, so that the limits hold between samples too [-].
constexpr double speed_plan_margin = 1e-4;
// Most rounds of planning and checking before giving up with Error(infeasible) [-].
constexpr int max_speed_plan_rounds = 200;
// Neighbouring stretches held below their feeds by the limits at caps this close (relative to
// the first of them) share the lowest cap [-]: see level_bound_caps().
constexpr double cap_level_tolerance = 1e-3;
// Share of a stretch's acceleration that its cap leaves free at every sample, so that a speed
// change can still enter or leave a stretch held at a limit [-]: see cruise_bound_with_room().
constexpr double cap_acceleration_room = 0.05;

namespace detail {

// The largest of a sample's values over their limits at speed v and tangential acceleration a
// (1 at a limit) [-].
template <typename K>
double limit_ratio(const PathSample& p, const MachineLimits& lim, double v, double a) {
  double r = v / lim.max_speed;
  for (int i = 0; i < K::joint_count; ++i) {
    r = std::max(r, std::fabs(v * p.jt(i)) / lim.max_joint_velocity);
    r = std::max(r, std::fabs(a * p.jt(i) + v * v * p.g(i)) / lim.max_joint_acceleration);
  }
  return std::max(r, (v * v * p.curvature + a * p.tangent).norm() / lim.max_acceleration);
}

// True when a sample at speed v and tangential acceleration a breaks a limit scaled by `scale`
// (limit_ratio() above it); then writes the largest acceleration that would hold at v (0 when
// none) [mm/s^2].
template <typename K>
bool breaks_limits(const PathSample& p, const MachineLimits& lim, double v, double a, double scale,
                   double& a_ok) {
  if (!(limit_ratio<K>(p, lim, v, a) > scale)) return false;
  a_ok = std::numeric_limits<double>::infinity();
  const double A = lim.max_joint_acceleration * scale;
  for (int i = 0; i < K::joint_count; ++i) {
    const double jt = std::fabs(p.jt(i)), g = std::fabs(p.g(i));
    if (std::fabs(a * p.jt(i) + v * v * p.g(i)) > A)
      a_ok = std::min(a_ok, jt > 0 ? std::max((A - v * v * g) / jt, 0.0) : 0.0);
  }
  const double Am = lim.max_acceleration * scale, normal = v * v * p.curvature.norm();
  if ((v * v * p.curvature + a * p.tangent).norm() > Am)
    a_ok = std::min(a_ok, normal < Am ? std::sqrt((Am - normal) * (Am + normal)) : 0.0);
  return true;
}

// Index of the last stretch beginning at or before arc length s (the first before 0), trying
// `from` and the next before a binary search.
inline std::size_t stretch_at(const std::vector<double>& begin, double s, std::size_t from) {
  const std::size_t n = begin.size();
  for (std::size_t j = std::min(from, n - 1); j < std::min(from + 2, n); ++j)
    if (begin[j] <= s && (j + 1 == n || begin[j + 1] > s)) return j;
  const auto it = std::upper_bound(begin.begin(), begin.end(), s);
  return it == begin.begin() ? 0 : static_cast<std::size_t>(it - begin.begin()) - 1;
}

// A sample's place in its own segment: samples at a segment's ends share their arc length with
// the neighbouring segment, whose geometry (a blend's curvature) they do not have.
struct SegmentSpan {
  double lo = 0, hi = 0;  // arc length of the segment's ends [mm]
  double tol = 0;         // rounding allowed in comparisons of arc lengths [mm]
  // s moved inside [lo + tol, hi - tol] (the middle when the segment is shorter than 2 tol).
  double inside(double s) const {
    return hi - lo > 2 * tol ? std::clamp(s, lo + tol, hi - tol) : (lo + hi) / 2;
  }
};

inline SegmentSpan span_of(const Path& path, const PathSample& p, double tol) {
  const Segment<double>& seg = path.segment(p.where.segment);
  return {seg.start, seg.start + seg.length, tol};
}

// The highest constant speed [mm/s] at sample p at which a tangential acceleration of +-room
// [mm/s^2] still keeps every limit; writes the binding limit and joint. A stretch capped at the
// bound for room = 0 has no acceleration left (sqrt(A^2 - v^4 kappa^2) is 0 at that speed), so a
// ramp could not reach its cap without breaking a limit: the repair then lowered the cap by 2 %,
// which made a new dip to ramp out of, one stretch further on every round.
template <typename K>
double cruise_bound_with_room(const PathSample& p, const MachineLimits& lim, double room,
                              LimitKind& kind, int& joint) {
  LowestBound low{lim.max_speed};
  for (int i = 0; i < K::joint_count; ++i) {
    const double jt = std::fabs(p.jt(i)), g = std::fabs(p.g(i));
    low.consider(ratio_or_inf(lim.max_joint_velocity, jt), LimitKind::joint_velocity, i);
    const double left = std::max(lim.max_joint_acceleration - room * jt, 0.0);
    low.consider(std::sqrt(ratio_or_inf(left, g)), LimitKind::joint_acceleration, i);
  }
  const double A = lim.max_acceleration, left = std::sqrt(std::max((A - room) * (A + room), 0.0));
  low.consider(std::sqrt(ratio_or_inf(left, p.curvature.norm())), LimitKind::tool_acceleration, -1);
  return low.result(kind, joint);
}

// Lowers each stretch's cap to the constant speed its samples allow with
// cap_acceleration_room of its acceleration left (no ramps).
template <typename K>
void cap_by_limits(const Path& path, const std::vector<PathSample>& samples,
                   const MachineLimits& lim, RunSpeedPlan& plan) {
  MachineLimits scaled = lim;
  scaled.max_joint_velocity *= 1 - speed_plan_margin;
  scaled.max_joint_acceleration *= 1 - speed_plan_margin;
  scaled.max_acceleration *= 1 - speed_plan_margin;
  scaled.max_speed *= 1 - speed_plan_margin;
  const double tol = 1e-9 * std::max(1.0, path.length());
  std::size_t j = 0;
  for (const PathSample& p : samples) {
    const SegmentSpan span = span_of(path, p, tol);
    j = stretch_at(plan.begin, span.inside(p.where.s), j);
    LimitKind kind;
    int joint;
    const double room = cap_acceleration_room * plan.stretches[j].acceleration;
    const double v = cruise_bound_with_room<K>(p, scaled, room, kind, joint);
    // A sample where a line is split between two stretches bounds both.
    const bool split = j > 0 && std::fabs(plan.begin[j] - p.where.s) <= tol &&
                       p.where.s > span.lo + tol && p.where.s < span.hi - tol;
    for (std::size_t k : {j, split ? j - 1 : j}) {
      if (!(v < plan.bindings[k].speed)) continue;
      plan.bindings[k] = {v < plan.requested[k], v, kind, joint, p.where.s, p.where.position};
      plan.stretches[k].cap = std::max(std::min(v, plan.requested[k]), 1e-6);
    }
  }
}

// Gives every chain of neighbouring stretches that the limits hold below their feeds, at caps
// within cap_level_tolerance of the chain's first, the lowest cap of the chain (each loses at
// most twice that share of its speed). Why: such a stretch cruises at its limit, with no
// tangential acceleration left, so a change between two nearly equal caps (a helix's blends
// differ in the fifth digit) breaks a limit; each repair round then moved the change one
// stretch on, and a run of thousands of such blends ran out of rounds.
inline void level_bound_caps(RunSpeedPlan& plan) {
  const std::size_t n = plan.stretches.size();
  const auto joins = [&](std::size_t j, double first) {
    return !plan.bindings[j].bound ||
           std::fabs(plan.stretches[j].cap - first) <= cap_level_tolerance * first;
  };
  for (std::size_t i = 0, j = 0; i < n; i = j) {
    j = i + 1;
    if (!plan.bindings[i].bound) continue;
    const double first = plan.stretches[i].cap;
    double lowest = first;
    std::size_t end = j;  // one past the chain's last bound stretch
    for (; j < n && joins(j, first); ++j) {
      if (!plan.bindings[j].bound) continue;
      lowest = std::min(lowest, plan.stretches[j].cap);
      end = j + 1;
    }
    for (std::size_t k = i; k < end; ++k)
      if (plan.bindings[k].bound) plan.stretches[k].cap = lowest;
    j = end;
  }
}

// Lowers the acceleration of stretch j, whose transition broke a limit at sample p at speed v,
// to what the limit allows there (`allowed`); when that is next to nothing, the transition
// should not pass there at that speed: the cap comes down instead.
template <typename K>
void repair_stretch(RunSpeedPlan& plan, std::size_t j, const PathSample& p, double v,
                    double allowed, const MachineLimits& lim) {
  SpeedStretch& s = plan.stretches[j];
  if (allowed > 0.5 * cap_acceleration_room * s.acceleration) {
    s.acceleration = std::min(s.acceleration, allowed) * 0.98;
    return;
  }
  s.acceleration *= 0.5;
  s.cap = std::max(std::min(s.cap, v * 0.98), 1e-6);
  if (plan.bindings[j].bound) return;
  LimitKind kind;
  int joint;
  sample_bound<K>(p, lim, 0.0, 1.0, plan.profile.length, kind, joint);
  plan.bindings[j] = {true, plan.bindings[j].speed, kind, joint, p.where.s, p.where.position};
}

// After repair_stretch() lowered the acceleration of stretch j, bound at its cap, for a ramp
// that enters it at speed v (leaves it, for a ramp down): the rest of that ramp, up to the cap
// at the new acceleration, lies on the next stretches of the same cap (the previous ones for a
// ramp down), faster still and with no more room, so they get that acceleration now. Without
// this each round moved the ramp's end one stretch on: a vase-mode spiral of blends at their
// limit took one round per blend.
inline void extend_repair(RunSpeedPlan& plan, std::size_t j, double v, bool rising) {
  const SpeedStretch& at = plan.stretches[j];
  if (!plan.bindings[j].bound || !(at.cap > v)) return;
  double left = (at.cap * at.cap - v * v) / (2 * at.acceleration) - at.length;
  const std::size_t n = plan.stretches.size();
  for (std::size_t k = rising ? j + 1 : j - 1; k < n && left > 0; k = rising ? k + 1 : k - 1) {
    SpeedStretch& next = plan.stretches[k];
    if (next.cap != at.cap) {
      if (plan.bindings[k].bound) break;
      continue;  // a line between two blends of the chain: no curvature to leave room for
    }
    next.acceleration = std::min(next.acceleration, at.acceleration);
    left -= next.length;
  }
}

// Speed at arc length s on piece q of constant acceleration [mm/s].
inline double speed_on(const ProfilePiece<double>& q, double s) {
  return std::sqrt(std::max(q.v0 * q.v0 + 2 * q.a0 * (s - q.s0), 0.0));
}

// Speed and tangential acceleration of a profile at one arc length [mm/s, mm/s^2].
struct PieceState {
  double v = 0, a = 0;
};

// Time [s] after piece q's start at which it reaches arc length s, within [0, duration]: s(tau)
// increases (v >= 0 on a piece), so Newton's method kept inside a shrinking bracket finds it.
inline double time_on(const ProfilePiece<double>& q, double s, double duration) {
  const double ds = s - q.s0;
  double lo = 0, hi = std::max(duration, 0.0);
  double tau = q.v0 > 0 ? std::clamp(ds / q.v0, lo, hi) : 0.5 * hi;
  for (int i = 0; i < 100 && hi - lo > 1e-15 * hi; ++i) {
    const double f = tau * (q.v0 + tau * (q.a0 / 2 + tau * q.j / 6)) - ds;
    (f > 0 ? hi : lo) = tau;
    const double slope = q.v0 + tau * (q.a0 + tau * q.j / 2);
    double next = slope > 0 ? tau - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == tau) break;
    tau = next;
  }
  return tau;
}

// Speed and acceleration at arc length s on piece k of `profile`: in closed form on a piece of
// constant acceleration, through time_on() on a piece with jerk.
inline PieceState state_on(const PlannedProfile& profile, std::size_t k, double s) {
  const ProfilePiece<double>& q = profile.pieces[k];
  if (q.j == 0) return {speed_on(q, s), q.a0};
  const double next = k + 1 < profile.pieces.size() ? profile.pieces[k + 1].t0 : profile.end_time;
  const double tau = time_on(q, s, next - q.t0);
  return {std::max(q.v0 + tau * (q.a0 + tau * q.j / 2), 0.0), q.a0 + tau * q.j};
}

// Index of the piece holding arc length s (binary search).
inline std::size_t piece_at(const PlannedProfile& profile, double s) {
  const auto it =
      std::upper_bound(profile.pieces.begin(), profile.pieces.end(), s,
                       [](double x, const ProfilePiece<double>& q) { return x < q.s0; });
  return it == profile.pieces.begin() ? 0
                                      : static_cast<std::size_t>(it - profile.pieces.begin()) - 1;
}

// On a blend a ramp crosses, speed and acceleration change along it while the curvature peaks:
// the worst place lies between samples. Appends to `extra` the samples at the maximum of
// limit_ratio() found by Brent's method about the worst of the blend's samples [first, last),
// and at every piece boundary inside the blend.
template <typename K>
void ramp_blend_samples(const Path& path, const K& kin, const PlannedProfile& profile,
                        const MachineLimits& lim, const PathSample* first, const PathSample* last,
                        std::vector<PathSample>& extra) {
  const Segment<double>& seg = path.segment(first->where.segment);
  const double lo = seg.start, hi = seg.start + seg.length;
  const std::size_t k0 = piece_at(profile, lo), k1 = piece_at(profile, hi);
  bool ramp = false;
  for (std::size_t k = k0; k <= k1; ++k)
    ramp = ramp || profile.pieces[k].a0 != 0 || profile.pieces[k].j != 0;
  if (!ramp) return;
  PathSample sample;
  const auto ratio_at = [&](double u) {
    if (!evaluate_sample(path, kin, first->where.segment, u, sample)) return 0.0;
    const PieceState q = state_on(profile, piece_at(profile, sample.where.s), sample.where.s);
    return limit_ratio<K>(sample, lim, q.v, q.a);
  };
  std::vector<Probe> probes;
  for (const PathSample* p = first; p != last; ++p) {
    const PieceState q = state_on(profile, piece_at(profile, p->where.s), p->where.s);
    probes.push_back({p->where.u, limit_ratio<K>(*p, lim, q.v, q.a)});
  }
  std::size_t m = 0;
  for (std::size_t i = 1; i < probes.size(); ++i)
    if (probes[i].f > probes[m].f) m = i;
  if (m > 0 && m + 1 < probes.size()) {
    const double u = refine_maximum(ratio_at, probes[m - 1], probes[m], probes[m + 1], 24);
    ratio_at(u);
    extra.push_back(sample);
  }
  for (std::size_t k = k0 + 1; k <= k1; ++k) {
    const double sb = profile.pieces[k].s0;
    if (!(sb > lo && sb < hi)) continue;
    const auto at = path.locate(sb);
    if (evaluate_sample(path, kin, at.segment, at.u, sample)) extra.push_back(sample);
  }
}

// The worst place a stretch breaks a limit at: the sample, the speed there and the tangential
// acceleration that would hold there [mm/s, mm/s^2].
struct StretchViolation {
  bool found = false;
  PathSample sample;
  double v = 0, allowed = 0;
  bool rising = false;  // the piece there speeds up (else it slows down or cruises) [-]
};

// Checks one sample against the pieces that the ticks on its segment can see at its arc length
// (two where pieces meet, to rounding), charging a broken limit to the stretch that made the
// piece there, on the piece's side of the sample; keeps each stretch's worst.
template <typename K>
void charge_sample(const Path& path, const PathSample& p, const MachineLimits& lim,
                   const RunSpeedPlan& plan, double tol, std::vector<StretchViolation>& worst) {
  const std::vector<ProfilePiece<double>>& pieces = plan.profile.pieces;
  const double s = p.where.s;
  const SegmentSpan span = span_of(path, p, tol);
  const std::size_t at = piece_at(plan.profile, s);
  const std::size_t first = at > 0 ? at - 1 : 0, last = std::min(at + 1, pieces.size() - 1);
  for (std::size_t k = first; k <= last; ++k) {
    const double lo = pieces[k].s0;
    const double hi = k + 1 < pieces.size() ? pieces[k + 1].s0 : plan.profile.length;
    if (!(s >= lo - tol && s <= hi + tol)) continue;
    // A piece that just touches the segment's end is stepped on the neighbouring segment.
    if (std::fabs(s - span.lo) <= tol && !(hi > s + tol)) continue;
    if (std::fabs(s - span.hi) <= tol && !(lo < s - tol)) continue;
    const PieceState q = state_on(plan.profile, k, std::clamp(s, lo, hi));
    const double v = q.v;
    double allowed = 0;
    if (!breaks_limits<K>(p, lim, v, q.a, 1 - speed_plan_margin / 2, allowed)) continue;
    const SegmentSpan common{std::max(lo, span.lo), std::min(hi, span.hi), tol};
    const std::size_t j = stretch_at(plan.begin, common.inside(s), 0);
    if (!worst[j].found || allowed < worst[j].allowed) worst[j] = {true, p, v, allowed, q.a > 0};
  }
}

// Appends to `extra` a sample at every boundary of a piece with jerk, on lines too: a triangle
// in acceleration peaks there, between the grid's samples.
template <typename K>
void jerk_boundary_samples(const Path& path, const K& kin, const PlannedProfile& profile,
                           std::vector<PathSample>& extra) {
  PathSample sample;
  for (std::size_t k = 1; k < profile.pieces.size(); ++k) {
    if (profile.pieces[k].j == 0 && profile.pieces[k - 1].j == 0) continue;
    const double sb = profile.pieces[k].s0;
    if (!(sb > 0 && sb < path.length())) continue;
    const auto at = path.locate(sb);
    if (evaluate_sample(path, kin, at.segment, at.u, sample)) extra.push_back(sample);
  }
}

// Checks the planned profile at every sample of `grid`, on every blend a ramp crosses at its
// worst point and at each piece boundary (ramp_blend_samples()), and at every boundary of a
// piece with jerk (jerk_boundary_samples()), against the limits scaled by
// 1 - speed_plan_margin / 2 (charge_sample()). Returns the worst violation of each stretch.
template <typename K>
std::vector<StretchViolation> find_violations(const Path& path, const K& kin,
                                              const std::vector<PathSample>& grid,
                                              const MachineLimits& lim, const RunSpeedPlan& plan) {
  std::vector<PathSample> extra;
  for (std::size_t a = 0, b = 0; a < grid.size(); a = b) {
    b = a;
    while (b < grid.size() && grid[b].where.segment == grid[a].where.segment) ++b;
    if (path.segment(grid[a].where.segment).kind != SegmentKind::line)
      ramp_blend_samples<K>(path, kin, plan.profile, lim, grid.data() + a, grid.data() + b, extra);
  }
  jerk_boundary_samples<K>(path, kin, plan.profile, extra);
  std::vector<StretchViolation> worst(plan.stretches.size());
  const double tol = 1e-9 * std::max(1.0, path.length());
  for (const PathSample& p : grid) charge_sample<K>(path, p, lim, plan, tol, worst);
  for (const PathSample& p : extra) charge_sample<K>(path, p, lim, plan, tol, worst);
  return worst;
}

// Lowers the acceleration (or the cap) of every stretch find_violations() charges, each to what
// its worst sample allows. Returns the number of stretches changed.
template <typename K>
std::size_t repair_transitions(const Path& path, const K& kin, const std::vector<PathSample>& grid,
                               const MachineLimits& lim, RunSpeedPlan& plan) {
  const std::vector<StretchViolation> worst = find_violations<K>(path, kin, grid, lim, plan);
  std::size_t count = 0;
  for (std::size_t j = 0; j < worst.size(); ++j) {
    if (!worst[j].found) continue;
    ++count;
    const double cap = plan.stretches[j].cap;
    const double end = plan.begin[j] + (worst[j].rising ? 0.0 : plan.stretches[j].length);
    const double v = state_on(plan.profile, piece_at(plan.profile, end), end).v;
    repair_stretch<K>(plan, j, worst[j].sample, worst[j].v, worst[j].allowed, lim);
    if (plan.stretches[j].cap == cap) extend_repair(plan, j, v, worst[j].rising);
  }
  return count;
}

}  // namespace detail

// The speed plan of `path` on kinematics `kin` within `limits`: `requested` holds the stretches
// in path order with their requested feed as cap and their acceleration, `begin` the arc length
// where each begins (begin[0] = 0, increasing, the lengths adding up to the path's length).
// Throws Error(config) for bad limits or stretches, Error(workspace) outside the workspace,
// Error(infeasible) when no profile is found within max_speed_plan_rounds.
//
//   const RunSpeedPlan plan = plan_run_speed(path, delta, limits, stretches, begins, 1e-3);
//   Stepper stepper(path, plan.profile.view(), StepperMode::exact);
template <typename K>
RunSpeedPlan plan_run_speed(const Path& path, const K& kin, const MachineLimits& limits,
                            std::vector<SpeedStretch> requested, std::vector<double> begin,
                            double servo_period, const ScanSettings& scan = {}) {
  validate(limits);
  if (requested.empty() || requested.size() != begin.size())
    throw Error(ErrorKind::config, "a speed plan needs one start per stretch");
  RunSpeedPlan plan;
  plan.requested.reserve(requested.size());
  for (const SpeedStretch& s : requested) plan.requested.push_back(s.cap);
  plan.stretches = std::move(requested);
  plan.begin = std::move(begin);
  plan.bindings.assign(plan.stretches.size(), StretchBinding{});
  const std::vector<PathSample> samples = path_samples(path, kin, scan);
  detail::cap_by_limits<K>(path, samples, limits, plan);
  detail::level_bound_caps(plan);
  for (plan.rounds = 1; plan.rounds <= max_speed_plan_rounds; ++plan.rounds) {
    plan.profile = plan_profile(plan.stretches, servo_period);
    if (detail::repair_transitions<K>(path, kin, samples, limits, plan) == 0) return plan;
  }
  throw Error(ErrorKind::infeasible, "no speed profile keeps every machine limit after " +
                                         std::to_string(max_speed_plan_rounds) + " rounds");
}

// The trapezoid of `profile` as planned pieces, for the same checks as a planned profile.
inline PlannedProfile trapezoid_pieces(const TrapezoidProfile<double>& profile) {
  PlannedProfile p;
  p.length = profile.length();
  p.ticks = profile.ticks();
  p.period = profile.period();
  p.end_time = profile.duration();
  const double t1 = profile.cruise_begin(), t2 = profile.cruise_end();
  const double v = profile.peak_speed(), a1 = profile.acceleration(), a2 = profile.deceleration();
  const double s1 = 0.5 * a1 * t1 * t1;
  p.pieces.push_back({0.0, 0.0, 0.0, a1, 0.0});
  if (t2 > t1) p.pieces.push_back({t1, s1, v, 0.0, 0.0});
  p.pieces.push_back({t2, s1 + v * (t2 - t1), v, -a2, 0.0});
  return p;
}

// True when the trapezoid of `motion` on `path` keeps every limit at every sample of `samples`
// (path_samples()), on the blends its ramps cross also between samples: the check of
// plan_run_speed() for the constant-speed policies.
template <typename K>
bool trapezoid_holds(const Path& path, const K& kin, const std::vector<PathSample>& samples,
                     const MotionSettings& motion, const MachineLimits& limits) {
  RunSpeedPlan plan;
  plan.profile = trapezoid_pieces(TrapezoidProfile<double>(path.length(), motion));
  plan.stretches = {{path.length(), motion.speed, motion.acceleration}};
  plan.begin = {0.0};
  for (const auto& v : detail::find_violations<K>(path, kin, samples, limits, plan))
    if (v.found) return false;
  return true;
}

}  // namespace steadyfeed
