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
#include <type_traits>
#include <utility>

namespace steadyfeed {

// Outcome of a kinematics call, in the convention of TickStatus: ok is zero, errors negative.
enum class KinematicsStatus : int {
  ok = 0,                     // the point is inside the workspace
  arm_unreachable = -1,       // L_i^2 - dx_i^2 - dy_i^2 <= 0: the arm cannot reach the point
  arm_too_flat = -2,          // arm closer to horizontal than the minimum arm angle
  carriage_below_min = -3,    // carriage (joint) below its lower travel limit
  carriage_above_max = -4,    // carriage (joint) above its upper travel limit
  no_solution = -5,           // forward: the joint values match no effector position
  outside_print_radius = -6,  // tool farther from the centre than the print radius (or taper)
  z_below_min = -7,           // tool below the lowest allowed z
  z_above_max = -8,           // tool above the highest allowed z (the endstops)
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
// Templated on the scalar like BasicSetpoint; kinematics compute in double.
template <typename Scalar = double>
struct BasicJointState {
  using Vector = Eigen::Matrix<Scalar, 3, 1>;
  Vector position = Vector::Zero();      // q [mm]
  Vector velocity = Vector::Zero();      // qd [mm/s]
  Vector acceleration = Vector::Zero();  // qdd [mm/s^2]
};

// The double-precision joint state, the one kinematics write.
using JointState = BasicJointState<double>;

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

}  // namespace steadyfeed
