#pragma once
// The trapezoidal time law s(t) of one run: accelerate from rest, cruise at constant speed,
// decelerate to rest, ending exactly on a servo tick (paper section 3, MATH section 4).

#include <cmath>
#include <cstdint>

#include "steadyfeed/core/tick_status.hpp"

namespace steadyfeed {

// What the caller asks of a run's motion.
// The defaults are those of the configuration (config/default.yaml: planner.acceleration and
// planner.servo_period; the speed is that of point lists when planner.speed is unset).
struct MotionSettings {
  double speed = 40.0;           // cruise speed v_c [mm/s], > 0
  double acceleration = 1000.0;  // ramp acceleration a [mm/s^2], > 0
  double servo_period = 1e-3;    // time between setpoints Ts [s], > 0
};

// The first setting that is not a positive finite number as a negative status, or
// TickStatus::working when all are valid. noexcept, for firmware built without exceptions.
inline TickStatus motion_check(const MotionSettings& m) noexcept {
  if (!(std::isfinite(m.speed) && m.speed > 0)) return TickStatus::invalid_speed;
  if (!(std::isfinite(m.acceleration) && m.acceleration > 0))
    return TickStatus::invalid_acceleration;
  if (!(std::isfinite(m.servo_period) && m.servo_period > 0))
    return TickStatus::invalid_servo_period;
  return TickStatus::working;
}

namespace detail {

// Smallest whole number of ticks >= x, treating x within 1e-9 of an integer as that integer [-].
inline double whole_ticks(double x) noexcept {
  const double r = std::round(x);
  const double n = std::fabs(x - r) <= 1e-9 * std::fmax(1.0, x) ? r : std::ceil(x);
  return std::fmax(n, 1.0);
}

}  // namespace detail

// s(t), v(t), a(t) of one run in closed form. The total time is a whole number of servo periods:
// when the plain trapezoid would end between ticks, the deceleration is lengthened (softened) by
// up to two periods so that cruise stays at exactly v_c; a run too short for that uses a
// symmetric profile with the full acceleration and a slightly lower peak speed.
template <typename Scalar = double>
class TrapezoidProfile {
 public:
  // Kinematic state along the path at one instant.
  struct State {
    Scalar s = 0;  // arc length [mm]
    Scalar v = 0;  // speed [mm/s]
    Scalar a = 0;  // tangential acceleration [mm/s^2]
  };

  // An empty profile (zero length, zero ticks).
  TrapezoidProfile() = default;

  // Profile for a run of `length` [mm] with settings already validated.
  TrapezoidProfile(Scalar length, const MotionSettings& m) noexcept
      : length_(length), period_(static_cast<Scalar>(m.servo_period)) {
    const double S = static_cast<double>(length), v = m.speed, a = m.acceleration,
                 ts = m.servo_period;
    if (!(S > 0)) return;
    const double ramp = v * v / (2 * a);
    double t1, t2, total, v_peak, a1, a2;
    bool cruise_ok = false;
    if (S >= 2 * ramp) {
      const double cruise = (S - 2 * ramp) / v;
      const double plain = 2 * v / a + cruise;
      const double n = detail::whole_ticks(plain / ts);
      const double extra = n * ts - plain;  // in [0, ts)
      if (cruise >= extra) {
        // Lengthen deceleration by 2*extra and shorten cruise by extra: same area, same v_c.
        cruise_ok = true;
        v_peak = v;
        a1 = a;
        t1 = v / a;
        t2 = t1 + cruise - extra;
        total = n * ts;
        a2 = v / (total - t2);
      }
    }
    if (!cruise_ok) {
      // Symmetric profile with ramps at a and peak v_peak <= v_c taking exactly n ticks:
      // S = v_peak (T - v_peak / a)  =>  v_peak = a/2 (T - sqrt(T^2 - 4 S / a)).
      const double shortest = S >= 2 * ramp ? 2 * v / a + (S - 2 * ramp) / v : 2 * std::sqrt(S / a);
      total = detail::whole_ticks(shortest / ts) * ts;
      const double disc = std::fmax(total * total - 4 * S / a, 0.0);
      v_peak = a / 2 * (total - std::sqrt(disc));
      if (!(v_peak > 0)) v_peak = S / total;  // degenerate: effectively one tick
      a1 = a2 = a;
      t1 = v_peak / a;
      t2 = total - t1;
      if (t2 < t1) t1 = t2 = total / 2, a1 = a2 = 2 * v_peak / total;
    }
    v_peak_ = static_cast<Scalar>(v_peak);
    a1_ = static_cast<Scalar>(a1);
    a2_ = static_cast<Scalar>(a2);
    t1_ = static_cast<Scalar>(t1);
    t2_ = static_cast<Scalar>(t2);
    total_ = static_cast<Scalar>(total);
    ticks_ = static_cast<std::int64_t>(std::llround(total / ts));
    s1_ = static_cast<Scalar>(0.5 * a1 * t1 * t1);
    reaches_cruise_ = cruise_ok;
  }

  // State at time t [s]; before 0 at rest at the start, after the end at rest at the end.
  State at(Scalar t) const noexcept {
    if (!(t > 0)) return {0, 0, 0};
    if (t >= total_) return {length_, 0, 0};
    if (t < t1_) return {Scalar(0.5) * a1_ * t * t, a1_ * t, a1_};
    if (t <= t2_) return {s1_ + v_peak_ * (t - t1_), v_peak_, 0};
    // Measured from the end so that s reaches the length exactly.
    const Scalar tau = total_ - t;
    return {length_ - Scalar(0.5) * a2_ * tau * tau, a2_ * tau, -a2_};
  }

  // State at tick k (t = k Ts); tick ticks() is the end, exactly.
  State at_tick(std::int64_t k) const noexcept {
    if (k >= ticks_) return {length_, 0, 0};
    return at(static_cast<Scalar>(k) * period_);
  }

  Scalar length() const noexcept { return length_; }                // run length [mm]
  Scalar duration() const noexcept { return total_; }               // total time, k Ts [s]
  std::int64_t ticks() const noexcept { return ticks_; }            // periods from start to end
  Scalar period() const noexcept { return period_; }                // servo period [s]
  Scalar peak_speed() const noexcept { return v_peak_; }            // cruise or peak speed [mm/s]
  Scalar cruise_begin() const noexcept { return t1_; }              // end of acceleration [s]
  Scalar cruise_end() const noexcept { return t2_; }                // start of deceleration [s]
  Scalar acceleration() const noexcept { return a1_; }              // ramp-up acceleration [mm/s^2]
  Scalar deceleration() const noexcept { return a2_; }              // ramp-down, magnitude [mm/s^2]
  bool reaches_cruise() const noexcept { return reaches_cruise_; }  // cruise at the asked speed

 private:
  Scalar length_ = 0, period_ = 0, v_peak_ = 0, a1_ = 0, a2_ = 0, t1_ = 0, t2_ = 0, total_ = 0,
         s1_ = 0;
  std::int64_t ticks_ = 0;
  bool reaches_cruise_ = false;
};

}  // namespace steadyfeed
