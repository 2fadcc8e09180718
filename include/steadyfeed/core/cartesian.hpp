#pragma once
// Cartesian (gantry) kinematics: joints are the axes, q = p. Same members as LinearDelta, so one
// pipeline serves both machine types.

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "steadyfeed/core/kinematics.hpp"

namespace steadyfeed {

// Identity kinematics with optional axis travel limits, reported with the carriage statuses.
//
//   const Cartesian gantry(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(300, 300, 200));
//   JointState js;
//   gantry.joint_state(p, v, a, js);  // js.position == p
class Cartesian {
 public:
  static constexpr int joint_count = 3;  // X, Y, Z axes
  // Joint i is axis i: J = I and G = k, so the joint terms are bounded by the tangent and the
  // curvature alone (choose_speed() uses this to skip blends that cannot bind).
  static constexpr bool joints_are_axes = true;

  // Unlimited travel, for machines whose limits are checked elsewhere.
  Cartesian() noexcept
      : lower_(Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())),
        upper_(Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())) {}
  // Travel limits per axis [mm]; trusts lower <= upper (plan/checks.hpp has make_cartesian, which checks).
  Cartesian(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) noexcept
      : lower_(lower), upper_(upper) {}

  // "axis X", "axis Y", "axis Z" for messages.
  static const char* joint_name(int joint) noexcept {
    static const char* const names[3] = {"axis X", "axis Y", "axis Z"};
    return joint >= 0 && joint < 3 ? names[joint] : "no axis";
  }

  // Lower travel limits [mm].
  const Eigen::Vector3d& lower() const noexcept { return lower_; }
  // Upper travel limits [mm].
  const Eigen::Vector3d& upper() const noexcept { return upper_; }

  // The first axis (X, Y, Z) outside its travel at p [mm].
  WorkspaceCheck workspace(const Eigen::Vector3d& p) const noexcept {
    for (int i = 0; i < 3; ++i) {
      if (p(i) < lower_(i)) return {KinematicsStatus::carriage_below_min, i};
      if (p(i) > upper_(i)) return {KinematicsStatus::carriage_above_max, i};
    }
    return {};
  }

  // q = p [mm].
  KinematicsStatus inverse(const Eigen::Vector3d& p, Eigen::Vector3d& q) const noexcept {
    q = p;
    return workspace(p).status;
  }

  // p = q [mm].
  KinematicsStatus forward(const Eigen::Vector3d& q, Eigen::Vector3d& p) const noexcept {
    p = q;
    return workspace(p).status;
  }

  // qd = v [mm/s].
  KinematicsStatus joint_velocity(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                  Eigen::Vector3d& qd) const noexcept {
    qd = v;
    return workspace(p).status;
  }

  // qdd = a [mm/s^2].
  KinematicsStatus joint_acceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      const Eigen::Vector3d& a,
                                      Eigen::Vector3d& qdd) const noexcept {
    (void)v;
    qdd = a;
    return workspace(p).status;
  }

  // The per-tick call: q = p [mm], qd = v [mm/s], qdd = a [mm/s^2].
  KinematicsStatus joint_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& a, JointState& out) const noexcept {
    out.position = p;
    out.velocity = v;
    out.acceleration = a;
    return workspace(p).status;
  }

  // Feasibility-scan terms: J t = t [1], G = k [1/mm].
  KinematicsStatus tangent_terms(const Eigen::Vector3d& p, const Eigen::Vector3d& t,
                                 const Eigen::Vector3d& k, Eigen::Vector3d& jt,
                                 Eigen::Vector3d& g) const noexcept {
    jt = t;
    g = k;
    return workspace(p).status;
  }

 private:
  Eigen::Vector3d lower_, upper_;
};


}  // namespace steadyfeed
