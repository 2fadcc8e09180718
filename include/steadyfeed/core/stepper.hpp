#pragma once
// The per-servo-tick interpolator: one call per tick advances the curve parameter so that the
// tool moves at constant speed along a path, with trapezoidal ramps (paper section 3-4).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/core/speed_profile.hpp"

namespace steadyfeed {

// How the curve parameter is advanced.
enum class StepperMode : std::uint8_t {
  taylor,  // the paper's second-order Taylor update (eq. 4-5) with segment hand-over (eq. 11-13)
  exact,   // u from the arc length s(t) of the profile: fitted inverse or safeguarded Newton
};

// One servo tick's output.
template <typename Scalar = double>
struct BasicSetpoint {
  using Vector = Eigen::Matrix<Scalar, 3, 1>;
  std::int64_t tick = 0;                 // tick index k from the start of the run
  Scalar t = 0;                          // time k Ts [s]
  Scalar s = 0;                          // arc length from the run's start [mm]
  Scalar speed = 0;                      // path speed [mm/s]
  Scalar tangential_acceleration = 0;    // d speed / dt [mm/s^2]
  Vector position = Vector::Zero();      // tool position [mm]
  Vector velocity = Vector::Zero();      // tool velocity [mm/s]
  Vector acceleration = Vector::Zero();  // tool acceleration, tangential plus normal [mm/s^2]
  std::size_t segment = 0;               // index of the segment in the path
  Scalar u = 0;                          // parameter within that segment [-]
};

// The double-precision setpoint.
using Setpoint = BasicSetpoint<double>;

// Steps one run of a path from rest to rest, one call per servo tick. Construction is noexcept
// and checks its input once (status() says what it found); step() is noexcept, allocates
// nothing, does no I/O, and its work is bounded by a constant: at most Path::linear_scan + 64
// segment comparisons to find the segment (binary search beyond a few segments, however short
// they are) and Path::max_newton_steps arc-length evaluations. The path (and a planned
// profile's pieces) must outlive the stepper. Interpolator (interpolator.hpp) adds the joints.
//
//   MotionSettings motion;
//   motion.speed = 20.0;          // mm/s
//   motion.acceleration = 100.0;  // mm/s^2
//   motion.servo_period = 1e-3;   // s
//   Stepper stepper(path, motion);
//   Setpoint sp;
//   TickStatus status;
//   do {
//     status = stepper.step(sp);
//     if (is_error(status)) break;  // describe(status) says why
//     send_to_drive(sp.position);
//   } while (status == TickStatus::working);
template <typename Scalar = double>
class BasicStepper {
 public:
  using Path = BasicPath<Scalar>;
  using Setpoint = BasicSetpoint<Scalar>;
  using Vector = Eigen::Matrix<Scalar, 3, 1>;
  // Most ticks a run may take [-]: 1e12, about 31 years at 1 ms.
  static constexpr double max_ticks = 1e12;
  // Segments the Taylor hand-over crosses in one tick before it falls back to a search.
  static constexpr int max_taylor_handovers = 16;

  // Whether a path can be stepped with a trapezoid of these settings: TickStatus::working, or
  // the negative status of the first problem found. noexcept.
  static TickStatus check(const Path& path, const MotionSettings& motion) noexcept {
    const TickStatus settings = motion_check(motion);
    if (is_error(settings)) return settings;
    if (const TickStatus p = path_check(path); is_error(p)) return p;
    // The tick counter is 64-bit; a run longer than max_ticks (31 years at 1 ms) is a mistake in
    // the settings (a speed of 1e-300 mm/s, say), not a run.
    const double ticks = (static_cast<double>(path.length()) / motion.speed +
                          2 * motion.speed / motion.acceleration) /
                         motion.servo_period;
    if (!(ticks < max_ticks)) return TickStatus::too_many_ticks;
    return TickStatus::working;
  }

  // Whether a path can be stepped along a planned profile: TickStatus::working, or why not.
  static TickStatus check(const Path& path, const PiecewiseProfile<Scalar>& profile) noexcept {
    if (const TickStatus p = path_check(path); is_error(p)) return p;
    if (const TickStatus p = profile_check(profile); is_error(p)) return p;
    const Scalar gap = std::fabs(profile.length() - path.length());
    if (!(gap <= Scalar(1e-9) * std::max(path.length(), Scalar(1))))
      return TickStatus::profile_length_mismatch;
    return TickStatus::working;
  }

  // Steps `path` with the trapezoid of `motion`. noexcept; allocates nothing. When
  // check(path, motion) fails, status() and every step() return that error and write nothing.
  BasicStepper(const Path& path, const MotionSettings& motion,
               StepperMode mode = StepperMode::exact) noexcept
      : path_(&path), mode_(mode), status_(check(path, motion)) {
    if (!is_error(status_)) profile_ = TrapezoidProfile<Scalar>(path.length(), motion);
    start(profile_.ticks(), profile_.period());
  }

  // Steps `path` along a planned profile (plan/feed_planner.hpp), whose pieces must outlive the
  // stepper. noexcept. When check(path, profile) fails, step() returns that error.
  BasicStepper(const Path& path, const PiecewiseProfile<Scalar>& profile,
               StepperMode mode = StepperMode::exact) noexcept
      : path_(&path), mode_(mode), status_(check(path, profile)) {
    if (!is_error(status_)) {
      pieces_ = profile;
      piecewise_ = true;
    }
    start(pieces_.ticks(), pieces_.period());
  }

  // Back to the start of the run.
  void reset() noexcept {
    tick_ = 0;
    segment_ = 0;
    u_ = 0;
    s_in_segment_ = 0;
    ds_du_ = 0;
    minus_d2u_ds2_ = 0;
    fitted_du_ds_ = 0;
    piece_ = 0;
    previous_ = {};
    done_ = false;
  }

  // Writes the setpoint of the next tick into `out` and says whether more follow. The first call
  // gives the start point at t = 0; the call that returns finished gives the end point exactly,
  // at rest. Calls after that repeat the end point. A stepper whose construction check failed
  // returns that (negative) status and leaves `out` alone.
  [[nodiscard]] TickStatus step(Setpoint& out) noexcept {
    if (__builtin_expect(is_error(status_), 0)) return status_;
    const std::int64_t k = std::min(tick_, ticks_);
    if (k >= ticks_) {
      write_end(out, k);
      done_ = true;
      return TickStatus::finished;
    }
    const State state = state_at(k);
    if (mode_ == StepperMode::exact) {
      locate_exact(state.s);
    } else {
      if (k > 0) advance_taylor(previous_);
      previous_ = state;
    }
    write(out, k, state);
    ++tick_;
    return TickStatus::working;
  }

  // What construction found: TickStatus::working when the input can be stepped, else the error
  // every step() returns.
  TickStatus status() const noexcept { return status_; }
  // True once the final setpoint has been produced, or when there is nothing to step.
  bool done() const noexcept { return done_ || is_error(status_); }
  // Number of setpoints a full run produces (ticks + 1, counting t = 0).
  std::int64_t setpoint_count() const noexcept { return ticks_ + 1; }
  // The trapezoid in use (an empty one when stepping a planned profile).
  const TrapezoidProfile<Scalar>& profile() const noexcept { return profile_; }
  // The planned profile in use (an empty one when stepping a trapezoid).
  const PiecewiseProfile<Scalar>& planned_profile() const noexcept { return pieces_; }
  // The path being stepped.
  const Path& path() const noexcept { return *path_; }
  // The mode chosen at construction.
  StepperMode mode() const noexcept { return mode_; }

 private:
  static TickStatus path_check(const Path& path) noexcept {
    if (path.empty() || !(path.length() > Scalar(0))) return TickStatus::empty_path;
    if (!std::isfinite(static_cast<double>(path.length()))) return TickStatus::path_not_finite;
    return TickStatus::working;
  }

  void start(std::int64_t ticks, Scalar period) noexcept {
    ticks_ = ticks;
    period_ = period;
    reset();
  }

  using State = typename TrapezoidProfile<Scalar>::State;

  // The time law's state at tick k: the trapezoid's, or the planned profile's from its cursor.
  State state_at(std::int64_t k) noexcept {
    if (__builtin_expect(piecewise_, 0)) return pieces_.at_tick(k, piece_);
    return profile_.at_tick(k);
  }

  // Exact mode: find the segment holding s, then u: on a line directly, on a flat blend from
  // its fitted inverse u(s) (with du/ds for write()), otherwise by Newton from the
  // second-order Taylor prediction out of the previous tick's state (eq. 4 in arc length),
  // which is close enough that one Newton step usually lands within rounding.
  void locate_exact(Scalar s) noexcept {
    const std::size_t i = path_->find_segment(s, segment_);
    // Entering a segment: the fitted pieces of a G2 blend after it are asked into the cache (a
    // hint; a path of many short G2 blends has more pieces than stay there).
    if (i != segment_) path_->prefetch_g2(i + 1);
    const auto& seg = path_->segment(i);
    const Scalar local = s - seg.start;
    if (seg.inverse >= 0) {
      // The ends exactly, as parameter_at() gives them; the rate there from the polynomial.
      // fitted_du_ds_ = 0 where the fit's rate is not accurate enough (every float fit).
      const Scalar inside = std::min(std::max(local, Scalar(0)), seg.length);
      Scalar u;
      if (seg.kind == SegmentKind::g2) {
        const auto fitted = path_->fitted(i, inside);  // picks and mirrors the piece
        u = fitted.u;
        fitted_du_ds_ = fitted.du_ds;
      } else if (const auto& inverse = path_->inverse(i); inverse.has_rate()) {
        // Parabolas keep their direct path: one fit, no piece to pick.
        const auto fitted = inverse.with_rate(inside);
        u = fitted.u;
        fitted_du_ds_ = fitted.du_ds;
      } else {
        u = inverse(inside);
        fitted_du_ds_ = 0;
      }
      segment_ = i;
      s_in_segment_ = local;
      u_ = local <= Scalar(0) ? Scalar(0) : local >= seg.length ? Scalar(1) : u;
      return;
    }
    fitted_du_ds_ = 0;
    Scalar guess;
    if (i == segment_ && ds_du_ > Scalar(0)) {
      const Scalar ds = local - s_in_segment_;
      guess = u_ + ds / ds_du_ - ds * ds / Scalar(2) * minus_d2u_ds2_;
    } else {
      guess = seg.length > Scalar(0) ? local / seg.length : Scalar(0);
    }
    segment_ = i;
    s_in_segment_ = local;
    u_ = path_->parameter_at(i, local, guess);
  }

  // Taylor mode: the paper's eq. 5 from the state of the previous tick, with the hand-over of
  // eq. 11-13 when the step runs past the segment's end.
  void advance_taylor(const State& prev) noexcept {
    const Scalar ts = period_;
    const auto jet = path_->segment(segment_).jet(u_);
    const Scalar speed = jet.first.norm();
    if (!(speed > Scalar(0))) return;
    const Scalar curl = jet.first.dot(jet.second) / (speed * speed * speed * speed);
    const Scalar next =
        u_ + prev.v * ts / speed + ts * ts / Scalar(2) * (prev.a / speed - prev.v * prev.v * curl);
    if (next <= Scalar(1)) {
      u_ = std::max(next, u_);
      return;
    }
    // Distance this step covers, and the part of it left on the current segment (eq. 12).
    Scalar distance = prev.v * ts + Scalar(0.5) * prev.a * ts * ts;
    for (int handover = 0; handover < max_taylor_handovers; ++handover) {
      distance -= remaining_on_segment(segment_, u_);
      if (segment_ + 1 >= path_->size()) {
        u_ = 1;
        return;
      }
      ++segment_;
      // Eq. 11 (eq. 13 for a line): u at `distance` into the new segment.
      const auto j0 = path_->segment(segment_).jet(Scalar(0));
      const Scalar sp0 = j0.first.norm();
      if (!(sp0 > Scalar(0))) {
        u_ = 1;
        continue;
      }
      const Scalar c0 = j0.first.dot(j0.second) / (sp0 * sp0 * sp0 * sp0);
      const Scalar carried = std::max(distance, Scalar(0));
      u_ = carried / sp0 - carried * carried / Scalar(2) * c0;
      if (u_ <= Scalar(1)) {
        u_ = std::max(u_, Scalar(0));
        return;
      }
      u_ = 0;
    }
    // More very short segments than the hand-over bound: place the point by arc length.
    const Scalar s = path_->segment(segment_).start + std::max(distance, Scalar(0));
    segment_ = path_->find_segment(s, segment_);
    u_ = path_->parameter_at(segment_, s - path_->segment(segment_).start, Scalar(0));
  }

  // Eq. 12: the Taylor-consistent distance from u_f to the end of segment i, the root of
  // (c/2) d^2 - d / |b'| + (1 - u_f) = 0 nearest zero (exact for lines, where c = 0).
  Scalar remaining_on_segment(std::size_t i, Scalar uf) const noexcept {
    const auto j = path_->segment(i).jet(uf);
    const Scalar speed = j.first.norm();
    const Scalar rest = Scalar(1) - uf;
    if (!(speed > Scalar(0))) return Scalar(0);
    const Scalar c = j.first.dot(j.second) / (speed * speed * speed * speed);
    const Scalar inv = Scalar(1) / speed;
    const Scalar disc = inv * inv - Scalar(2) * c * rest;
    // Written to avoid cancellation: d = 2 rest / (1/|b'| + sqrt(1/|b'|^2 - 2 c rest)).
    if (disc < Scalar(0)) return rest * speed;
    return Scalar(2) * rest / (inv + std::sqrt(disc));
  }

  // `st` by value: by reference GCC keeps it in memory and reloads speed and acceleration as
  // one pair after two single stores, a store-forwarding stall that cost 5 ns a tick.
  void write(Setpoint& out, std::int64_t k, const State st) noexcept {
    const auto& seg = path_->segment(segment_);
    if (seg.kind == SegmentKind::line && mode_ == StepperMode::exact) {
      // The edge's direction is the tangent and the curvature is zero: no square root needed.
      ds_du_ = seg.length;
      minus_d2u_ds2_ = 0;
      out.tick = k;
      out.t = static_cast<Scalar>(k) * period_;
      out.segment = segment_;
      out.u = u_;
      out.position = (Scalar(1) - u_) * seg.p0 + u_ * seg.p2;
      out.speed = st.v;
      out.tangential_acceleration = st.a;
      out.s = st.s;
      out.velocity = st.v * seg.direction;
      out.acceleration = st.a * seg.direction;
      return;
    }
    write_blend(out, k, st);
  }

  // write() on a blend (or on a line in Taylor mode).
  void write_blend(Setpoint& out, std::int64_t k, const State st) noexcept {
    const auto& seg = path_->segment(segment_);
    out.tick = k;
    out.t = static_cast<Scalar>(k) * period_;
    out.segment = segment_;
    out.u = u_;
    out.speed = st.v;
    out.tangential_acceleration = st.a;
    out.s = mode_ == StepperMode::exact ? st.s : seg.start + path_->arc_length(segment_, u_);
    if (fitted_du_ds_ > Scalar(0)) {  // exact mode, on a fitted blend whose fit has_rate()
      // A fitted blend (a parabola or a G2 blend) with an accurate rate r = du/ds = 1/|b'|: the
      // tangent needs no square root and no division, which waited on each other and were
      // the slowest part of a tick on a path of flat blends. With tangent b' r and curvature
      // vector (b'' - (b''.b') r^2 b') r^2, the acceleration is a combination of b' and b''.
      // A fitted parabola's middle control point is 0 (BasicPath fits no other): the point is
      // v^2 e0 + u^2 e2 about the vertex, and the derivatives the same as Bezier::jet()'s.
      const Vector e0 = seg.local.control_point(0), e2 = seg.local.control_point(2);
      const Scalar u = u_, v = Scalar(1) - u;
      Vector point, first, second;
      if (seg.kind == SegmentKind::g2) {
        const auto j = seg.local_g2().jet(u);
        point = j.point;
        first = j.first;
        second = j.second;
      } else {
        point = (v * v) * e0 + (u * u) * e2;
        first = Scalar(2) * (u * e2 - v * e0);
        second = Scalar(2) * (e0 + e2);
      }
      const Scalar r = fitted_du_ds_, r2 = r * r, v2r2 = st.v * st.v * r2;
      out.position = seg.p1 + point;
      out.velocity = (st.v * r) * first;
      out.acceleration = (st.a * r - v2r2 * (r2 * second.dot(first))) * first + v2r2 * second;
      return;
    }
    const auto jet = seg.jet(u_);
    const Scalar speed = jet.first.norm();
    const Scalar inv = speed > Scalar(0) ? Scalar(1) / speed : Scalar(0);
    // Kept for the next tick's prediction, |b'| and (b'.b'')/|b'|^4 at u, only where it is
    // used: a blend whose u comes from Newton.
    if (mode_ == StepperMode::exact && !path_->has_inverse(segment_)) {
      ds_du_ = speed;
      minus_d2u_ds2_ = jet.first.dot(jet.second) * (inv * inv) * (inv * inv);
    }
    out.position = jet.point;
    if (speed > Scalar(0)) {
      const Vector tangent = jet.first * inv;
      // Curvature vector: the part of b'' normal to the tangent, over |b'|^2.
      const Vector curvature = (jet.second - jet.second.dot(tangent) * tangent) * (inv * inv);
      out.velocity = st.v * tangent;
      out.acceleration = st.a * tangent + st.v * st.v * curvature;
    } else {
      out.velocity.setZero();
      out.acceleration.setZero();
    }
  }

  void write_end(Setpoint& out, std::int64_t k) noexcept {
    segment_ = path_->size() - 1;
    u_ = 1;
    out.tick = k;
    out.t = static_cast<Scalar>(k) * period_;
    out.s = path_->length();
    out.speed = 0;
    out.tangential_acceleration = 0;
    out.position = path_->end_point();
    out.velocity.setZero();
    out.acceleration.setZero();
    out.segment = segment_;
    out.u = 1;
  }

  const Path* path_;
  StepperMode mode_;
  TickStatus status_;  // the construction check; an error stops every step()
  TrapezoidProfile<Scalar> profile_;
  PiecewiseProfile<Scalar> pieces_;
  bool piecewise_ = false;  // step pieces_, not profile_
  std::int64_t ticks_ = 0;  // ticks of the time law in use [-]
  Scalar period_ = 0;       // servo period [s]
  std::size_t piece_ = 0;   // cursor into pieces_ [-]
  State previous_{};        // the time law's state at the previous tick (Taylor mode)
  std::int64_t tick_ = 0;
  std::size_t segment_ = 0;
  Scalar u_ = 0;
  Scalar s_in_segment_ = 0;   // arc length of u_ from the segment start, exact mode [mm]
  Scalar ds_du_ = 0;          // |b'(u_)|, the parametric speed [mm]
  Scalar minus_d2u_ds2_ = 0;  // (b'.b'') / |b'|^4 at u_, which is -d2u/ds2 [1/mm^2]
  Scalar fitted_du_ds_ = 0;   // exact mode: du/ds at u_ on a fitted blend whose fit has_rate(),
                              // else 0 (set by every locate_exact()) [1/mm]
  bool done_ = false;
};

// The double-precision stepper.
using Stepper = BasicStepper<double>;

}  // namespace steadyfeed
