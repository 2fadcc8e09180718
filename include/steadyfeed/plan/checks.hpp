#pragma once
// Planning-time forms of the core's noexcept checks: each throws steadyfeed::Error with a
// message naming what is wrong, for host code that uses exceptions. Firmware calls the core's
// check functions (geometry_problem, motion_check, Stepper::check) and reads their status.

#include <Eigen/Core>
#include <cstddef>
#include <cstdio>
#include <string>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/speed_profile.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

// Throws Error(config) naming the first setting that is not a positive finite number, with the
// values found.
inline void validate(const MotionSettings& m) {
  const TickStatus status = motion_check(m);
  if (!is_error(status)) return;
  throw Error(ErrorKind::config, std::string(describe(status)) + " (got speed " +
                                     std::to_string(m.speed) + ", acceleration " +
                                     std::to_string(m.acceleration) + ", servo period " +
                                     std::to_string(m.servo_period) + ")");
}

// Throws Error(config) with a message naming the bad value of a delta geometry.
inline void validate(const LinearDeltaGeometry& geometry) {
  char message[320];
  if (geometry_problem(geometry, message, sizeof message)) throw Error(ErrorKind::config, message);
}

// Validates, then builds; throws Error(config).
inline LinearDelta make_linear_delta(const LinearDeltaGeometry& geometry) {
  validate(geometry);
  return LinearDelta(geometry);
}

// Throws Error(config) if a limit is NaN or lower > upper [mm].
inline Cartesian make_cartesian(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  static const char* const axis[3] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    if (!(lower(i) <= upper(i))) {
      char message[160];
      std::snprintf(message, sizeof message,
                    "cartesian: axis %s lower limit (%g mm) must not exceed upper limit (%g mm)",
                    axis[i], lower(i), upper(i));
      throw Error(ErrorKind::config, message);
    }
  }
  return Cartesian(lower, upper);
}

// Throws Error(config) for bad settings and Error(input) for a path the stepper cannot step
// with them, so that the stepper built next is known to work.
template <typename Scalar>
void require_steppable(const BasicPath<Scalar>& path, const MotionSettings& motion) {
  validate(motion);
  const TickStatus status = BasicStepper<Scalar>::check(path, motion);
  if (is_error(status)) throw Error(ErrorKind::input, describe(status));
}

// Throws Error(input) naming why a path cannot be stepped along a planned profile.
template <typename Scalar>
void require_steppable(const BasicPath<Scalar>& path, const PiecewiseProfile<Scalar>& profile) {
  const TickStatus status = BasicStepper<Scalar>::check(path, profile);
  if (is_error(status)) throw Error(ErrorKind::input, describe(status));
}

// Throws Error(workspace) naming the point by index and coordinates [mm], the failed limit and
// the joint, so the user can find it.
//
//   for (std::size_t i = 0; i < points.size(); ++i) check_workspace(delta, points[i], i);
template <typename Kinematics>
void check_workspace(const Kinematics& kinematics, const Eigen::Vector3d& point,
                     std::size_t index) {
  static_assert(is_kinematics_v<Kinematics>, "check_workspace needs a kinematics type");
  const WorkspaceCheck check = kinematics.workspace(point);
  if (check.status == KinematicsStatus::ok) return;
  char where[160];
  std::snprintf(where, sizeof where, "point %zu at (%.6g, %.6g, %.6g) mm", index, point.x(),
                point.y(), point.z());
  throw Error(ErrorKind::workspace, std::string(where) +
                                        " is outside the workspace: " + to_string(check.status) +
                                        " at " + Kinematics::joint_name(check.joint) + " (" +
                                        describe(check.status) + ")");
}

}  // namespace steadyfeed
