#pragma once
// The one result convention of the real-time API, numbered as Ruckig numbers its results:
// 0 working, 1 finished, negative values are errors. The construction checks of the stepper and
// the interpolator return the same type, so firmware needs no strings and no exceptions.

namespace steadyfeed {

// Result of a tick (step(), update()) or of a construction check (check(), status()).
enum class TickStatus : int {
  working = 0,           // a setpoint was written and more follow (from a check: ready to step)
  finished = 1,          // the setpoint written is the last one: the end point at rest
  invalid_speed = -100,  // MotionSettings::speed is not a positive finite mm/s
  invalid_acceleration = -101,     // MotionSettings::acceleration is not positive finite mm/s^2
  invalid_servo_period = -102,     // the servo period is not a positive finite number of s
  empty_path = -110,               // the path has no segments or no length
  path_not_finite = -111,          // the path's length is infinite or NaN
  too_many_ticks = -112,           // the run would take more than 1e12 servo ticks
  profile_empty = -120,            // the speed profile has no pieces
  profile_not_finite = -121,       // a piece of the speed profile is not finite
  profile_not_from_zero = -122,    // the speed profile does not start at t = 0
  profile_out_of_order = -123,     // the profile's pieces are not in time order
  profile_not_at_rest = -124,      // the profile does not come to rest within its ticks
  profile_length_mismatch = -125,  // the profile's length is not the path's
  profile_tick_count = -126,       // the profile takes fewer than 1 or more than 1e12 ticks
  profile_no_length = -127,        // the profile's length is not a positive finite mm
  outside_workspace = -200,        // the kinematics rejected a setpoint (see WorkspaceCheck)
};

// True for every negative status.
constexpr bool is_error(TickStatus status) noexcept {
  return static_cast<int>(status) < 0;
}

// A sentence about a status for logs and messages; never null.
constexpr const char* describe(TickStatus status) noexcept {
  switch (status) {
    case TickStatus::working:
      return "working";
    case TickStatus::finished:
      return "finished";
    case TickStatus::invalid_speed:
      return "speed must be a positive number of mm/s";
    case TickStatus::invalid_acceleration:
      return "acceleration must be a positive number of mm/s^2";
    case TickStatus::invalid_servo_period:
      return "servo period must be a positive number of s";
    case TickStatus::empty_path:
      return "cannot step an empty path";
    case TickStatus::path_not_finite:
      return "path length is not finite";
    case TickStatus::too_many_ticks:
      return "the run would take more than 1e12 servo ticks";
    case TickStatus::profile_empty:
      return "the speed profile has no pieces";
    case TickStatus::profile_not_finite:
      return "the speed profile has a piece that is not finite";
    case TickStatus::profile_not_from_zero:
      return "the speed profile must start at t = 0";
    case TickStatus::profile_out_of_order:
      return "the speed profile's pieces are not in time order";
    case TickStatus::profile_not_at_rest:
      return "the speed profile must come to rest within its ticks";
    case TickStatus::profile_length_mismatch:
      return "the speed profile's length is not the path's";
    case TickStatus::profile_tick_count:
      return "the speed profile must take between 1 and 1e12 servo ticks";
    case TickStatus::profile_no_length:
      return "the speed profile's length must be a positive number of mm";
    case TickStatus::outside_workspace:
      return "a setpoint is outside the machine's workspace";
  }
  return "unknown status";
}

}  // namespace steadyfeed
