// The one-call tick API: Interpolator steps the path and the kinematics together. Its joint
// setpoints are checked against an independent computation (the forward kinematics and finite
// differences of the joint positions), its statuses against the stepper's, and its tick against
// a counting allocator.
#define EIGEN_RUNTIME_NO_MALLOC  // lets the no-allocation test switch Eigen's heap off too
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <vector>

#include "counting_allocator.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/interpolator.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;

// The four-point path lifted into the default delta's workspace.
Path delta_path() {
  std::vector<Eigen::Vector3d> points = fx::four_points();
  for (Eigen::Vector3d& p : points) p += Eigen::Vector3d(-30, -10, 60);
  return fx::parabola_path(points, 1.0);
}

MotionSettings motion(double speed, double acceleration) {
  MotionSettings m;
  m.speed = speed;
  m.acceleration = acceleration;
  m.servo_period = 1e-3;
  return m;
}

TEST(Interpolator, JointsAreTheForwardKinematicsAndDifferentiateToTheirRates) {
  const Path path = delta_path();
  const LinearDelta delta;
  const MotionSettings m = motion(40, 800);
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Interpolator<LinearDelta> interpolator(path, m, delta, mode);
    ASSERT_EQ(interpolator.status(), TickStatus::working);
    std::vector<TickOutput> ticks;
    TickOutput out;
    TickStatus status;
    do {
      status = interpolator.update(out);
      ASSERT_FALSE(is_error(status)) << describe(status);
      ticks.push_back(out);
    } while (status == TickStatus::working);
    ASSERT_EQ(status, TickStatus::finished);
    ASSERT_EQ(static_cast<std::int64_t>(ticks.size()), interpolator.stepper().setpoint_count());
    double worst_position = 0, worst_velocity = 0, worst_acceleration = 0;
    for (std::size_t k = 0; k < ticks.size(); ++k) {
      Eigen::Vector3d p;
      ASSERT_EQ(delta.forward(ticks[k].joints.position, p), KinematicsStatus::ok);
      worst_position = std::max(worst_position, (p - ticks[k].tool.position).norm());
      if (k == 0 || k + 1 >= ticks.size()) continue;
      // Central differences of q at 1 ms: O(Ts^2) against the analytic qd and qdd.
      const Eigen::Vector3d q0 = ticks[k - 1].joints.position, q1 = ticks[k].joints.position,
                            q2 = ticks[k + 1].joints.position;
      const Eigen::Vector3d qd = (q2 - q0) / (2 * m.servo_period);
      const Eigen::Vector3d qdd = (q2 - 2 * q1 + q0) / (m.servo_period * m.servo_period);
      // Where the acceleration jumps (ramp ends, blend ends) a difference straddles the step.
      const double jump = (ticks[k + 1].tool.acceleration - ticks[k - 1].tool.acceleration).norm();
      if (jump > 1.0) continue;
      worst_velocity = std::max(worst_velocity, (qd - ticks[k].joints.velocity).norm());
      worst_acceleration =
          std::max(worst_acceleration, (qdd - ticks[k].joints.acceleration).norm());
    }
    EXPECT_LE(worst_position, 1e-9);
    std::printf("%s: |qd - dq/dt| <= %.3g mm/s, |qdd - d2q/dt2| <= %.3g mm/s^2\n",
                mode == StepperMode::exact ? "exact" : "taylor", worst_velocity,
                worst_acceleration);
    EXPECT_LE(worst_velocity, 1e-3);      // mm/s, against peaks of about 40 mm/s
    EXPECT_LE(worst_acceleration, 0.02);  // mm/s^2, against peaks of about 800 mm/s^2
    Eigen::Vector3d end;
    ASSERT_EQ(delta.forward(ticks.back().joints.position, end), KinematicsStatus::ok);
    EXPECT_LE((end - path.end_point()).norm(), 1e-9);
    EXPECT_EQ(ticks.back().joints.velocity.norm(), 0.0);
  }
}

TEST(Interpolator, ToolSetpointsAreTheSteppers) {
  const Path path = delta_path();
  const LinearDelta delta;
  const MotionSettings m = motion(20, 200);
  Interpolator<LinearDelta> interpolator(path, m, delta);
  Stepper stepper(path, m);
  TickOutput out;
  Setpoint sp;
  TickStatus a, b;
  do {
    a = interpolator.update(out);
    b = stepper.step(sp);
    ASSERT_EQ(a, b);
    ASSERT_EQ(out.tool.position, sp.position);
    ASSERT_EQ(out.tool.velocity, sp.velocity);
    ASSERT_EQ(out.tool.tick, sp.tick);
  } while (a == TickStatus::working);
}

TEST(Interpolator, SetpointOutsideTheWorkspaceStopsWithTheJointNamed) {
  // A gantry whose X travel ends at 35 mm, on a path that goes to x = 60.
  const Path path = fx::parabola_path(fx::four_points(), 1.0);
  const Cartesian gantry(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(35, 100, 100));
  Interpolator<Cartesian> interpolator(path, motion(20, 200), gantry);
  TickOutput out;
  TickStatus status;
  std::int64_t ticks = 0;
  do {
    status = interpolator.update(out);
    ++ticks;
  } while (status == TickStatus::working);
  EXPECT_EQ(status, TickStatus::outside_workspace);
  EXPECT_EQ(out.workspace.status, KinematicsStatus::carriage_above_max);
  EXPECT_EQ(out.workspace.joint, 0);
  EXPECT_GT(out.tool.position.x(), 35.0);
  EXPECT_LE(out.tool.position.x(), 35.0 + 20 * 1e-3 + 1e-12) << "stopped late";
  EXPECT_GT(ticks, 100);
}

TEST(Interpolator, RefusedInputIsAStatusOnEveryTick) {
  const Path path = delta_path();
  const LinearDelta delta;
  Interpolator<LinearDelta> interpolator(path, motion(20, -1), delta);
  EXPECT_EQ(interpolator.status(), TickStatus::invalid_acceleration);
  TickOutput out;
  out.tool.s = -1;
  EXPECT_EQ(interpolator.update(out), TickStatus::invalid_acceleration);
  EXPECT_EQ(interpolator.update(out), TickStatus::invalid_acceleration);
  EXPECT_EQ(out.tool.s, -1);
}

TEST(Interpolator, FloatOutputFollowsTheDoubleOne) {
  const Path path = delta_path();
  const BasicPath<float> narrow = path.cast<float>();
  const LinearDelta delta;
  const MotionSettings m = motion(20, 200);
  Interpolator<LinearDelta> wide(path, m, delta);
  BasicInterpolator<LinearDelta, float> small(narrow, m, delta);
  TickOutput a;
  BasicTickOutput<float> b;
  TickStatus sa, sb;
  double worst = 0;
  do {
    sa = wide.update(a);
    sb = small.update(b);
    ASSERT_EQ(sa, sb);
    worst = std::max(worst, (a.joints.position - b.joints.position.cast<double>()).norm());
  } while (sa == TickStatus::working);
  EXPECT_LE(worst, 1e-3);  // float positions near 300 mm carry about 3e-5 mm each
}

TEST(Interpolator, TickAllocatesNothing) {
  const Path path = delta_path();
  const LinearDelta delta;
  Interpolator<LinearDelta> interpolator(path, motion(40, 800), delta);
  TickOutput out;
  std::int64_t ticks = 0;
  const long before = fx::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  while (interpolator.update(out) == TickStatus::working) ++ticks;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(fx::allocation_count() - before, 0);
  EXPECT_GT(ticks, 1000);
}

}  // namespace
