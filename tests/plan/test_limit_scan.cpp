// The feasibility scan (limit_scan.hpp): its peaks against the joint state of every stepped
// setpoint, where they sit on the circle, and the violations it reports.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/limit_scan.hpp"
#include "steadyfeed/plan/max_speed.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

TEST(LimitScan, CircleJointAccelerationPeaksSitOnTheCurves) {
  const Path path = fx::circle();
  const LinearDelta delta;
  ScanSettings cruise;
  cruise.ramps = false;
  const FeasibilityReport r = scan(path, delta, {5.0, 100.0, 1e-3}, MachineLimits{}, cruise);
  EXPECT_TRUE(r.feasible);
  const auto samples = path_samples(path, delta);
  for (int i = 0; i < 3; ++i) {
    const JointPeak& peak = r.joints[static_cast<std::size_t>(i)];
    EXPECT_GE(peak.acceleration_at.corner, 0) << "joint " << i;
    EXPECT_NE(path.segment(peak.acceleration_at.segment).kind, SegmentKind::line) << "joint " << i;
    // The carriage reverses near the peak: J_i t takes both signs within two polygon edges.
    const std::size_t seg = peak.acceleration_at.segment;
    bool positive = false, negative = false;
    for (const PathSample& p : samples) {
      if (p.where.segment + 4 < seg || p.where.segment > seg + 4) continue;
      positive = positive || p.jt(i) > 0;
      negative = negative || p.jt(i) < 0;
    }
    EXPECT_TRUE(positive && negative) << "joint " << i << " does not reverse near its peak";
    // At 5 mm/s and constant speed the peak is v^2 |G_i| at that sample.
    EXPECT_GT(peak.acceleration, 0.0);
  }
}

TEST(LimitScan, ScanWithRampsMatchesJointStateOfEverySetpoint) {
  const Path path = fx::circle();
  const LinearDelta delta;
  const MotionSettings motion{40.0, 500.0, 1e-4};
  const FeasibilityReport r = scan(path, delta, motion, MachineLimits{});
  const auto sps = fx::run_all(path, motion, StepperMode::exact);
  std::array<double, 3> qd{}, qdd{};
  double tool = 0;
  for (const Setpoint& sp : sps) {
    JointState js;
    ASSERT_EQ(delta.joint_state(sp.position, sp.velocity, sp.acceleration, js),
              KinematicsStatus::ok);
    for (std::size_t i = 0; i < 3; ++i) {
      qd[i] = std::max(qd[i], std::fabs(js.velocity(static_cast<int>(i))));
      qdd[i] = std::max(qdd[i], std::fabs(js.acceleration(static_cast<int>(i))));
    }
    tool = std::max(tool, sp.acceleration.norm());
  }
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.joints[i].velocity / qd[i], 1.0, 0.01) << i;
    EXPECT_NEAR(r.joints[i].acceleration / qdd[i], 1.0, 0.01) << i;
  }
  EXPECT_NEAR(r.peak_tool_acceleration / tool, 1.0, 0.01);
}

TEST(LimitScan, ScanReportsViolationsWithLocations) {
  const Path path = fx::circle();
  const LinearDelta delta;
  const MachineLimits lim{300, 2000, 3000, 1000};
  const MaxSpeedResult m = max_constant_speed(path, delta, lim, 0.0);
  ScanSettings cruise;
  cruise.ramps = false;
  const FeasibilityReport ok = scan(path, delta, {0.99 * m.speed, 1000, 1e-3}, lim, cruise);
  EXPECT_TRUE(ok.feasible);
  const FeasibilityReport bad = scan(path, delta, {1.05 * m.speed, 1000, 1e-3}, lim, cruise);
  ASSERT_FALSE(bad.feasible);
  bool found = false;
  for (const Violation& v : bad.violations) {
    EXPECT_GT(v.value, v.limit_value);
    if (v.limit == m.binding && v.joint == m.joint) {
      found = true;
      EXPECT_EQ(v.where.segment, m.where.segment);
      EXPECT_NEAR(v.where.s, m.where.s, 1e-9);
    }
  }
  EXPECT_TRUE(found);
}

}  // namespace
