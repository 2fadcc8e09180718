#pragma once
// Shared types of the machine kinematics and the compile-time interface the pipeline expects
// (MATH section 5 and 6). No virtual functions: a kinematics is a template parameter.
//
// A type K is a kinematics if it has these members (checked by is_kinematics_v<K>):
//
//   static constexpr int joint_count;                       // number of joints, here 3
//   static const char* joint_name(int joint) noexcept;      // "tower A", "axis X" for messages
//   KinematicsStatus inverse(const Eigen::Vector3d& p,      // p [mm] -> q [mm]
//                            Eigen::Vector3d& q) const noexcept;
//   KinematicsStatus forward(const Eigen::Vector3d& q,      // q [mm] -> p [mm]
//                            Eigen::Vector3d& p) const noexcept;
//   KinematicsStatus joint_velocity(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
//                                   Eigen::Vector3d& qd) const noexcept;      // [mm/s]
//   KinematicsStatus joint_acceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
//                                       const Eigen::Vector3d& a,
//                                       Eigen::Vector3d& qdd) const noexcept; // [mm/s^2]
//   KinematicsStatus joint_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
//                                const Eigen::Vector3d& a,
//                                JointState& out) const noexcept;  // the per-tick call
//   KinematicsStatus tangent_terms(const Eigen::Vector3d& p, const Eigen::Vector3d& t,
//                                  const Eigen::Vector3d& k, Eigen::Vector3d& jt,
//                                  Eigen::Vector3d& g) const noexcept;  // MATH section 6
//   WorkspaceCheck workspace(const Eigen::Vector3d& p) const noexcept;
//
// Every per-tick member is noexcept, allocation-free and bounded, and returns finite values for
// finite input even outside the workspace; the status says whether they mean anything.

#include <Eigen/Core>
#include <cstddef>
#include <cstdio>
#include <string>
#include <type_traits>
#include <utility>

#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

// Outcome of a kinematics call; ok is zero so that a status can be tested like an error code.
enum class KinematicsStatus {
  ok = 0,                // the point is inside the workspace
  arm_unreachable,       // L_i^2 - dx_i^2 - dy_i^2 <= 0: the arm cannot reach the point
  arm_too_flat,          // arm closer to horizontal than the minimum arm angle
  carriage_below_min,    // carriage (joint) below its lower travel limit
  carriage_above_max,    // carriage (joint) above its upper travel limit
  no_solution,           // forward: the joint values match no effector position
  outside_print_radius,  // tool farther from the centre than the print radius (or its taper)
  z_below_min,           // tool below the lowest allowed z
  z_above_max,           // tool above the highest allowed z (the endstops)
};

// Identifier of a status, as spelled in the enum, for logs and tests; never null.
constexpr const char* to_string(KinematicsStatus status) noexcept {
  switch (status) {
    case KinematicsStatus::ok:
      return "ok";
    case KinematicsStatus::arm_unreachable:
      return "arm_unreachable";
    case KinematicsStatus::arm_too_flat:
      return "arm_too_flat";
    case KinematicsStatus::carriage_below_min:
      return "carriage_below_min";
    case KinematicsStatus::carriage_above_max:
      return "carriage_above_max";
    case KinematicsStatus::no_solution:
      return "no_solution";
    case KinematicsStatus::outside_print_radius:
      return "outside_print_radius";
    case KinematicsStatus::z_below_min:
      return "z_below_min";
    case KinematicsStatus::z_above_max:
      return "z_above_max";
  }
  return "unknown";
}

// A sentence about a status for users who do not know the enum; never null.
constexpr const char* describe(KinematicsStatus status) noexcept {
  switch (status) {
    case KinematicsStatus::ok:
      return "inside the workspace";
    case KinematicsStatus::arm_unreachable:
      return "the arm cannot reach the point";
    case KinematicsStatus::arm_too_flat:
      return "the arm is flatter than the minimum arm angle";
    case KinematicsStatus::carriage_below_min:
      return "the carriage is below its minimum";
    case KinematicsStatus::carriage_above_max:
      return "the carriage is above its maximum";
    case KinematicsStatus::no_solution:
      return "no effector position matches the joint values";
    case KinematicsStatus::outside_print_radius:
      return "the tool is outside machine.print_radius, which narrows near the top of a delta";
    case KinematicsStatus::z_below_min:
      return "the tool is below machine.minimum_z_position";
    case KinematicsStatus::z_above_max:
      return "the tool is above the lowest machine.position_endstop";
  }
  return "unknown";
}

// Which limit a point violates and at which joint, so that messages can name both.
struct WorkspaceCheck {
  KinematicsStatus status = KinematicsStatus::ok;  // the first failed limit, or ok
  int joint = -1;                                  // joint index 0..2 of that limit, -1 if ok
};

// Joint values of one servo tick, caller-owned so that the per-tick call needs no allocation.
struct JointState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // q [mm]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // qd [mm/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // qdd [mm/s^2]
};

namespace detail {

template <typename K, typename = void>
struct is_kinematics : std::false_type {};

template <typename K>
struct is_kinematics<
    K, std::void_t<
           decltype(K::joint_count), decltype(K::joint_name(0)),
           decltype(std::declval<const K&>().inverse(std::declval<const Eigen::Vector3d&>(),
                                                     std::declval<Eigen::Vector3d&>())),
           decltype(std::declval<const K&>().forward(std::declval<const Eigen::Vector3d&>(),
                                                     std::declval<Eigen::Vector3d&>())),
           decltype(std::declval<const K&>().joint_velocity(std::declval<const Eigen::Vector3d&>(),
                                                            std::declval<const Eigen::Vector3d&>(),
                                                            std::declval<Eigen::Vector3d&>())),
           decltype(std::declval<const K&>().joint_acceleration(
               std::declval<const Eigen::Vector3d&>(), std::declval<const Eigen::Vector3d&>(),
               std::declval<const Eigen::Vector3d&>(), std::declval<Eigen::Vector3d&>())),
           decltype(std::declval<const K&>().joint_state(
               std::declval<const Eigen::Vector3d&>(), std::declval<const Eigen::Vector3d&>(),
               std::declval<const Eigen::Vector3d&>(), std::declval<JointState&>())),
           decltype(std::declval<const K&>().tangent_terms(
               std::declval<const Eigen::Vector3d&>(), std::declval<const Eigen::Vector3d&>(),
               std::declval<const Eigen::Vector3d&>(), std::declval<Eigen::Vector3d&>(),
               std::declval<Eigen::Vector3d&>())),
           decltype(std::declval<const K&>().workspace(std::declval<const Eigen::Vector3d&>()))>>
    : std::bool_constant<std::is_same_v<
          decltype(std::declval<const K&>().workspace(std::declval<const Eigen::Vector3d&>())),
          WorkspaceCheck>&& noexcept(std::declval<const K&>()
                                         .joint_state(std::declval<const Eigen::Vector3d&>(),
                                                      std::declval<const Eigen::Vector3d&>(),
                                                      std::declval<const Eigen::Vector3d&>(),
                                                      std::declval<JointState&>()))> {};

}  // namespace detail

// True if K has the members listed at the top of this file, with a noexcept per-tick call.
template <typename K>
inline constexpr bool is_kinematics_v = detail::is_kinematics<K>::value;

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
// Planning-time check of one path point: throws Error(ErrorKind::workspace) naming the point by
// index and coordinates [mm], the failed limit and the joint, so the user can find it.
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
#endif

}  // namespace steadyfeed
