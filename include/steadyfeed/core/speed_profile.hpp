#pragma once
// A time law s(t) made of pieces of constant jerk, planned beforehand (feed_planner.hpp) and
// evaluated once per servo tick: the speed profile of a run that cruises at each stretch's own
// speed and changes speed only where it must (docs/math.md, "Speed profile"). Real-time part:
// noexcept, no allocation, bounded work.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/tick_status.hpp"

namespace steadyfeed {

// One piece of a profile: from time t0 on, s = s0 + v0 tau + a0 tau^2 / 2 + j tau^3 / 6 with
// tau = t - t0, until the next piece's t0 (or the profile's end).
template <typename Scalar = double>
struct ProfilePiece {
  Scalar t0 = 0;  // start time from the run's start [s]
  Scalar s0 = 0;  // arc length at t0 [mm]
  Scalar v0 = 0;  // speed at t0 [mm/s]
  Scalar a0 = 0;  // tangential acceleration at t0 [mm/s^2]
  Scalar j = 0;   // jerk, constant over the piece [mm/s^3]
};

// A read-only view of pieces stored elsewhere (the planner owns them; they must outlive the
// view), with the run's length and its whole number of servo ticks. The motion ends at rest at
// end_time(); the ticks from then on, the last at least, are the end point at rest, exactly.
template <typename Scalar = double>
class PiecewiseProfile {
 public:
  using State = typename TrapezoidProfile<Scalar>::State;
  using Piece = ProfilePiece<Scalar>;
  // Pieces a cursor scans linearly before it switches to binary search [-].
  static constexpr std::size_t linear_scan = 8;

  // An empty profile (no pieces, zero ticks).
  PiecewiseProfile() = default;

  // `count` pieces in time order, the first at t0 = 0, at rest at `length` [mm] from
  // `end_time` [s] on, which is at most `ticks` periods of `period` [s].
  PiecewiseProfile(const Piece* pieces, std::size_t count, Scalar length, std::int64_t ticks,
                   Scalar period, Scalar end_time) noexcept
      : pieces_(pieces),
        count_(count),
        length_(length),
        ticks_(ticks),
        period_(period),
        end_time_(end_time) {}

  // State at tick k (t = k Ts), searching forward from piece `cursor`, which is updated: calls
  // in increasing k cost at most linear_scan + 64 comparisons each. Tick ticks() and later are
  // the end at rest; s never exceeds length().
  State at_tick(std::int64_t k, std::size_t& cursor) const noexcept {
    if (k >= ticks_ || count_ == 0) return {length_, 0, 0};
    if (k <= 0) return {0, 0, pieces_[0].a0};
    const Scalar t = static_cast<Scalar>(k) * period_;
    if (t >= end_time_) return {length_, 0, 0};
    cursor = find_piece(t, cursor);
    const Piece& p = pieces_[cursor];
    const Scalar tau = t - p.t0;
    const Scalar s = p.s0 + tau * (p.v0 + tau * (p.a0 / Scalar(2) + tau * p.j / Scalar(6)));
    const Scalar v = p.v0 + tau * (p.a0 + tau * p.j / Scalar(2));
    return {std::min(s, length_), std::max(v, Scalar(0)), p.a0 + tau * p.j};
  }

  // Index of the piece holding time t [s], searching forward from `from`.
  std::size_t find_piece(Scalar t, std::size_t from) const noexcept {
    std::size_t i = std::min(from, count_ - 1);
    for (std::size_t k = 0; k < linear_scan; ++k) {
      if (i + 1 >= count_ || t < pieces_[i + 1].t0) return i;
      ++i;
    }
    std::size_t lo = i, hi = count_ - 1;  // answer in [lo, hi]
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      if (pieces_[mid].t0 <= t)
        lo = mid;
      else
        hi = mid - 1;
    }
    return lo;
  }

  bool empty() const noexcept { return count_ == 0; }                      // no pieces
  std::size_t size() const noexcept { return count_; }                     // pieces [count]
  const Piece& piece(std::size_t i) const noexcept { return pieces_[i]; }  // piece i
  Scalar length() const noexcept { return length_; }                       // run length [mm]
  std::int64_t ticks() const noexcept { return ticks_; }                   // periods, start to end
  Scalar period() const noexcept { return period_; }                       // servo period [s]
  Scalar duration() const noexcept { return static_cast<Scalar>(ticks_) * period_; }  // [s]
  Scalar end_time() const noexcept { return end_time_; }  // motion ends, at rest [s]

 private:
  const Piece* pieces_ = nullptr;
  std::size_t count_ = 0;
  Scalar length_ = 0;
  std::int64_t ticks_ = 0;
  Scalar period_ = 0;
  Scalar end_time_ = 0;
};

// Why a profile cannot be stepped (a negative status), or TickStatus::working when it can.
template <typename Scalar>
TickStatus profile_check(const PiecewiseProfile<Scalar>& profile) noexcept {
  if (profile.empty()) return TickStatus::profile_empty;
  if (!(profile.period() > Scalar(0)) || !std::isfinite(static_cast<double>(profile.period())))
    return TickStatus::invalid_servo_period;
  if (!(profile.ticks() >= 1) || !(static_cast<double>(profile.ticks()) < 1e12))
    return TickStatus::profile_tick_count;
  if (!(profile.length() > Scalar(0)) || !std::isfinite(static_cast<double>(profile.length())))
    return TickStatus::profile_no_length;
  if (profile.piece(0).t0 != Scalar(0)) return TickStatus::profile_not_from_zero;
  if (!(profile.end_time() <= profile.duration() && profile.end_time() > Scalar(0)))
    return TickStatus::profile_not_at_rest;
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const auto& p = profile.piece(i);
    if (!(std::isfinite(static_cast<double>(p.s0)) && std::isfinite(static_cast<double>(p.v0)) &&
          std::isfinite(static_cast<double>(p.a0)) && std::isfinite(static_cast<double>(p.j))))
      return TickStatus::profile_not_finite;
    if (i > 0 && !(p.t0 >= profile.piece(i - 1).t0)) return TickStatus::profile_out_of_order;
  }
  return TickStatus::working;
}

}  // namespace steadyfeed
