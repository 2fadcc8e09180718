#pragma once
// The tick API in one type: each update() steps the path one servo period and turns the tool
// setpoint into joint setpoints, with one status in the convention of TickStatus.

#include <Eigen/Core>
#include <type_traits>

#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/core/speed_profile.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/core/tick_status.hpp"

namespace steadyfeed {

// What one update() writes.
template <typename Scalar = double>
struct BasicTickOutput {
  BasicSetpoint<Scalar> tool;      // tool position, velocity, acceleration, path state
  BasicJointState<Scalar> joints;  // joint position [mm], velocity [mm/s], acceleration [mm/s^2]
  WorkspaceCheck workspace;        // the limit and joint a rejected setpoint broke, else ok
};

// Steps one run of a path from rest to rest and writes tool and joint setpoints per servo tick.
// Construction is noexcept and checks its input once (status()); update() is noexcept,
// allocates nothing, does no I/O, and does the stepper's bounded work plus one kinematics call.
// The path, the kinematics and a planned profile's pieces must outlive the interpolator.
//
//   MotionSettings motion;
//   motion.speed = 20.0;          // mm/s
//   motion.acceleration = 100.0;  // mm/s^2
//   motion.servo_period = 1e-3;   // s
//   Interpolator<LinearDelta> interpolator(path, motion, delta);
//   TickOutput out;
//   TickStatus status;
//   do {
//     status = interpolator.update(out);
//     if (is_error(status)) break;  // describe(status); out.workspace names the joint
//     send_to_drives(out.joints.position);
//   } while (status == TickStatus::working);
template <typename Kinematics, typename Scalar = double>
class BasicInterpolator {
  static_assert(is_kinematics_v<Kinematics>, "BasicInterpolator needs a kinematics type");

 public:
  using Path = BasicPath<Scalar>;
  using Output = BasicTickOutput<Scalar>;

  // A trapezoid of `motion` along `path`; see Stepper::check for what is refused.
  BasicInterpolator(const Path& path, const MotionSettings& motion, const Kinematics& kinematics,
                    StepperMode mode = StepperMode::exact) noexcept
      : stepper_(path, motion, mode), kinematics_(&kinematics) {}

  // A planned profile (plan/feed_planner.hpp) along `path`.
  BasicInterpolator(const Path& path, const PiecewiseProfile<Scalar>& profile,
                    const Kinematics& kinematics, StepperMode mode = StepperMode::exact) noexcept
      : stepper_(path, profile, mode), kinematics_(&kinematics) {}

  // What construction found: TickStatus::working when the input can be stepped.
  TickStatus status() const noexcept { return stepper_.status(); }

  // Writes the next tick's tool and joint setpoints. Returns working while more follow,
  // finished with the end point at rest, the construction error, or outside_workspace (with
  // out.workspace set) when the kinematics rejects the tool setpoint.
  [[nodiscard]] TickStatus update(Output& out) noexcept {
    const TickStatus status = stepper_.step(out.tool);
    if (is_error(status)) return status;
    const KinematicsStatus joints = write_joints(out);
    if (__builtin_expect(joints != KinematicsStatus::ok, 0)) {
      out.workspace = kinematics_->workspace(out.tool.position.template cast<double>());
      if (out.workspace.status == KinematicsStatus::ok) out.workspace.status = joints;
      return TickStatus::outside_workspace;
    }
    out.workspace = WorkspaceCheck{};
    return status;
  }

  // The stepper underneath, for its path, profile and counters.
  const BasicStepper<Scalar>& stepper() const noexcept { return stepper_; }

 private:
  KinematicsStatus write_joints(Output& out) const noexcept {
    if constexpr (std::is_same_v<Scalar, double>) {
      return kinematics_->joint_state(out.tool.position, out.tool.velocity, out.tool.acceleration,
                                      out.joints);
    } else {
      JointState joints;
      const KinematicsStatus status = kinematics_->joint_state(
          out.tool.position.template cast<double>(), out.tool.velocity.template cast<double>(),
          out.tool.acceleration.template cast<double>(), joints);
      out.joints.position = joints.position.cast<Scalar>();
      out.joints.velocity = joints.velocity.cast<Scalar>();
      out.joints.acceleration = joints.acceleration.cast<Scalar>();
      return status;
    }
  }

  BasicStepper<Scalar> stepper_;
  const Kinematics* kinematics_;
};

// The double-precision interpolator over kinematics K (LinearDelta, Cartesian).
template <typename Kinematics>
using Interpolator = BasicInterpolator<Kinematics, double>;

// The double-precision output of one update().
using TickOutput = BasicTickOutput<double>;

}  // namespace steadyfeed
