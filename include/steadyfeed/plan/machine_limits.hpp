#pragma once
// The machine limits a path is checked against and the names of the limits a result is about.
// Planning time: validate() throws steadyfeed::Error.

#include <cstdint>
#include <limits>
#include <string>

#include "steadyfeed/plan/error.hpp"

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

}  // namespace steadyfeed
