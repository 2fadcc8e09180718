// The fastest constant speed of a path (max_speed.hpp): against finite differences of the inverse
// kinematics of stepped setpoints, against the joint state of every setpoint, and against the
// closed-form parabola curvature on a Cartesian machine.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/limit_scan.hpp"
#include "steadyfeed/plan/max_speed.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

// Peaks measured from stepped setpoints, independently of the scan.
struct Measured {
  std::array<double, 3> qd{}, qdd{};
  double tool_acceleration = 0, speed = 0;
};

// Central differences of inverse(position) over cruise ticks whose three setpoints lie on one
// segment (a difference across a segment joint would see the curvature jump there).
Measured finite_difference_peaks(const Path& path, const LinearDelta& delta,
                                 const std::vector<Setpoint>& sps,
                                 const TrapezoidProfile<double>& pr, double ts) {
  Measured m;
  std::vector<Eigen::Vector3d> q(sps.size());
  for (std::size_t k = 0; k < sps.size(); ++k) delta.inverse(sps[k].position, q[k]);
  for (std::size_t k = 1; k + 1 < sps.size(); ++k) {
    if (sps[k - 1].t < pr.cruise_begin() || sps[k + 1].t > pr.cruise_end()) continue;
    if (sps[k - 1].segment != sps[k].segment || sps[k + 1].segment != sps[k].segment) continue;
    const Eigen::Vector3d qd = (q[k + 1] - q[k - 1]) / (2 * ts);
    const Eigen::Vector3d qdd = (q[k + 1] - 2 * q[k] + q[k - 1]) / (ts * ts);
    const Eigen::Vector3d acc =
        (sps[k + 1].position - 2 * sps[k].position + sps[k - 1].position) / (ts * ts);
    for (int i = 0; i < 3; ++i) {
      m.qd[static_cast<std::size_t>(i)] =
          std::max(m.qd[static_cast<std::size_t>(i)], std::fabs(qd(i)));
      m.qdd[static_cast<std::size_t>(i)] =
          std::max(m.qdd[static_cast<std::size_t>(i)], std::fabs(qdd(i)));
    }
    m.tool_acceleration = std::max(m.tool_acceleration, acc.norm());
    m.speed = std::max(m.speed, (sps[k + 1].position - sps[k - 1].position).norm() / (2 * ts));
  }
  (void)path;
  return m;
}

// The speed at which the measured peaks at speed v would just reach the limits, using qd ~ v and
// qdd, tool acceleration ~ v^2 at constant speed.
double scaled_speed(const Measured& m, const MachineLimits& lim, double v) {
  double out = std::min(lim.max_speed, v * lim.max_speed / m.speed);
  for (std::size_t i = 0; i < 3; ++i) {
    if (m.qd[i] > 0) out = std::min(out, v * lim.max_joint_velocity / m.qd[i]);
    if (m.qdd[i] > 0) out = std::min(out, v * std::sqrt(lim.max_joint_acceleration / m.qdd[i]));
  }
  if (m.tool_acceleration > 0)
    out = std::min(out, v * std::sqrt(lim.max_acceleration / m.tool_acceleration));
  return out;
}

TEST(MaxSpeed, MaxSpeedAgreesWithSteppedFiniteDifferences) {
  struct Case {
    const char* name;
    Path path;
    MachineLimits limits;
    LimitKind expected;
  };
  const std::vector<Case> cases = {
      {"circle, joint acceleration",
       fx::circle(),
       {inf, 3000, inf, inf},
       LimitKind::joint_acceleration},
      {"circle, joint velocity", fx::circle(), {100, inf, inf, inf}, LimitKind::joint_velocity},
      {"circle, tool acceleration",
       fx::circle(),
       {300, 3000, 1500, 300},
       LimitKind::tool_acceleration},
      {"four points, joint acceleration",
       fx::parabola_path(fx::four_points(), 1.0),
       {inf, 2000, inf, inf},
       LimitKind::joint_acceleration},
      {"spiral, joint acceleration",
       fx::parabola_path(fx::spiral(400, 0.5), 0.2),
       {inf, 2000, inf, inf},
       LimitKind::joint_acceleration},
  };
  const LinearDelta delta;
  const double ts = 1e-4;
  for (const Case& c : cases) {
    const MaxSpeedResult m = max_constant_speed(c.path, delta, c.limits, 0.0);
    ASSERT_TRUE(std::isfinite(m.speed) && m.speed > 0) << c.name;
    EXPECT_EQ(m.binding, c.expected) << c.name << ": " << to_string(m.binding);
    // A very high ramp acceleration makes the ramps negligibly short; only cruise ticks count.
    const MotionSettings motion{m.speed, 1e7, ts};
    const auto sps = fx::run_all(c.path, motion, StepperMode::exact);
    const Stepper probe(c.path, motion, StepperMode::exact);
    const Measured peaks = finite_difference_peaks(c.path, delta, sps, probe.profile(), ts);
    const double brute = scaled_speed(peaks, c.limits, m.speed);
    std::printf("%-34s scan %.4f mm/s (%s, joint %d, segment %zu)  brute force %.4f mm/s\n", c.name,
                m.speed, to_string(m.binding), m.joint, m.where.segment, brute);
    EXPECT_NEAR(brute / m.speed, 1.0, 0.01) << c.name;
  }
}

// Largest ratio |value| / limit over every setpoint, from joint_state() of the setpoint.
double worst_ratio(const Path& path, const LinearDelta& delta, const MachineLimits& lim,
                   const MotionSettings& motion) {
  double worst = 0;
  for (const Setpoint& sp : fx::run_all(path, motion, StepperMode::exact)) {
    JointState js;
    EXPECT_EQ(delta.joint_state(sp.position, sp.velocity, sp.acceleration, js),
              KinematicsStatus::ok);
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, std::fabs(js.velocity(i)) / lim.max_joint_velocity);
      worst = std::max(worst, std::fabs(js.acceleration(i)) / lim.max_joint_acceleration);
    }
    worst = std::max(worst, sp.acceleration.norm() / lim.max_acceleration);
    worst = std::max(worst, sp.speed / lim.max_speed);
  }
  return worst;
}

TEST(MaxSpeed, SteppingAtMaxSpeedKeepsEveryLimitAndTwoPercentMoreBreaksOne) {
  const LinearDelta delta;
  struct Case {
    const char* name;
    Path path;
    MachineLimits limits;
    double acceleration;
  };
  const std::vector<Case> cases = {
      {"circle, joint acceleration", fx::circle(), {300, 2000, 10000, 1000}, 2000},
      {"circle, tool acceleration", fx::circle(), {300, 3000, 3000, 300}, 1000},
      {"four points, joint acceleration",
       fx::parabola_path(fx::four_points(), 1.0),
       {300, 2000, 10000, 1000},
       500},
  };
  for (const Case& c : cases) {
    ScanSettings scan;
    scan.servo_period = 1e-4;
    const MaxSpeedResult m = max_constant_speed(c.path, delta, c.limits, c.acceleration, scan);
    const double at = worst_ratio(c.path, delta, c.limits, {m.speed, c.acceleration, 1e-4});
    const double above =
        worst_ratio(c.path, delta, c.limits, {1.02 * m.speed, c.acceleration, 1e-4});
    std::printf("%-34s %.3f mm/s (%s): worst ratio %.6f at 1x, %.6f at 1.02x\n", c.name, m.speed,
                to_string(m.binding), at, above);
    // The stepped ticks fall between samples; the scan resolves peaks to well below 0.1 %.
    EXPECT_LE(at, 1.0 + 1e-3) << c.name;
    EXPECT_GT(above, 1.0) << c.name;
    // The report at that speed agrees: feasible.
    const FeasibilityReport report =
        steadyfeed::scan(c.path, delta, {m.speed, c.acceleration, 1e-4}, c.limits);
    EXPECT_TRUE(report.feasible) << c.name;
    for (const Violation& v : report.violations)
      ADD_FAILURE() << c.name << ": " << to_string(v.limit) << " joint " << v.joint << " "
                    << v.value << " > " << v.limit_value << " at s = " << v.where.s;
  }
}

TEST(MaxSpeed, RampsOnlyLowerTheSpeed) {
  const Path path = fx::circle();
  const LinearDelta delta;
  const MachineLimits lim{300, 2000, 3000, 1000};
  const double cruise = max_constant_speed(path, delta, lim, 0.0).speed;
  double previous = cruise;
  for (double a : {100.0, 1000.0, 1900.0}) {
    const double v = max_constant_speed(path, delta, lim, a).speed;
    EXPECT_LE(v, previous + 1e-12) << a;
    previous = v;
  }
  // A ramp acceleration the machine cannot follow at the start: no speed is feasible.
  const MaxSpeedResult none = max_constant_speed(path, delta, {300, 2000, 500, 1000}, 600.0);
  EXPECT_EQ(none.speed, 0.0);
  EXPECT_EQ(none.binding, LimitKind::tool_acceleration);
}

TEST(MaxSpeed, CartesianClosedForms) {
  const int sides = 72;
  const double delta_mm = 0.45, theta = 2 * M_PI / sides;
  const Path path = fx::parabola_path(fx::polygon_circle(sides, 20.0), delta_mm);
  const Cartesian gantry;
  // Tool acceleration: v = sqrt(a_max / kappa_peak), kappa_peak = tan(theta/2)/(delta
  // cos(theta/2)).
  const double kappa = std::tan(theta / 2) / (delta_mm * std::cos(theta / 2));
  const MaxSpeedResult a = max_constant_speed(path, gantry, {inf, inf, 1000, inf}, 0.0);
  EXPECT_NEAR(a.speed, std::sqrt(1000 / kappa), 1e-9 * a.speed);
  EXPECT_EQ(a.binding, LimitKind::tool_acceleration);
  EXPECT_GE(a.where.corner, 0);
  EXPECT_NEAR(a.where.u, 0.5, 1e-6);  // a flat peak: u is found to about sqrt(eps)
  // Joint acceleration on a gantry is |k_i|; its peak over the circle is kappa_peak (the blend at
  // the vertex on an axis has k along that axis).
  const MaxSpeedResult g = max_constant_speed(path, gantry, {inf, 800, inf, inf}, 0.0);
  EXPECT_NEAR(g.speed, std::sqrt(800 / kappa), 1e-9 * g.speed);
  EXPECT_EQ(g.binding, LimitKind::joint_acceleration);
  // Joint velocity: |t_x| reaches 1 in the middle of the blend at the vertex on the y axis.
  const MaxSpeedResult v = max_constant_speed(path, gantry, {50, inf, inf, inf}, 0.0);
  EXPECT_NEAR(v.speed, 50.0, 1e-9);
  EXPECT_EQ(v.binding, LimitKind::joint_velocity);
  // Tool speed alone.
  const MaxSpeedResult s = max_constant_speed(path, gantry, {inf, inf, inf, 75}, 0.0);
  EXPECT_EQ(s.speed, 75.0);
  EXPECT_EQ(s.binding, LimitKind::tool_speed);
  // With ramps, far from both ends the bound is ((a_max^2 - a^2) / kappa^2)^(1/4).
  const MaxSpeedResult r = max_constant_speed(path, gantry, {inf, inf, 1000, inf}, 600.0);
  const double ramp_bound = std::pow((1000.0 * 1000 - 600.0 * 600) / (kappa * kappa), 0.25);
  EXPECT_LE(r.speed, a.speed);
  EXPECT_GE(r.speed, ramp_bound * (1 - 1e-9));
}

// corner_speeds() against the closed form of each corner, sqrt(a_max / kappa_peak), and
// slow_corners() picking exactly the corners below a floor.
TEST(MaxSpeed, CornerSpeedsHaveTheirClosedFormAndTheSlowestBecomesAStop) {
  const Path path = fx::parabola_path(fx::three_corners(), 0.5);
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, inf};
  const auto speeds = corner_speeds(path, gantry, lim);
  ASSERT_EQ(speeds.size(), 3u);
  for (const CornerSpeed& c : speeds) {
    const CornerReport& rep = path.corners()[static_cast<std::size_t>(c.corner)];
    const double kappa =
        std::tan(rep.turning_angle / 2) / (rep.delta * std::cos(rep.turning_angle / 2));
    EXPECT_NEAR(c.max.speed, std::sqrt(1000 / kappa), 1e-9 * c.max.speed) << c.vertex;
  }
  std::vector<double> sorted;
  for (const CornerSpeed& c : speeds) sorted.push_back(c.max.speed);
  std::sort(sorted.begin(), sorted.end());
  const auto stops = slow_corners(path, gantry, lim, 0.5 * (sorted[0] + sorted[1]));
  ASSERT_EQ(stops.size(), 1u);
  const auto slowest =
      std::min_element(speeds.begin(), speeds.end(),
                       [](const auto& a, const auto& b) { return a.max.speed < b.max.speed; });
  EXPECT_EQ(stops[0], slowest->vertex);
  EXPECT_TRUE(slow_corners(path, gantry, lim, 0.5 * sorted[0]).empty());
  EXPECT_EQ(slow_corners(path, gantry, lim, 2 * sorted[2]).size(), 3u);
  EXPECT_THROW(slow_corners(path, gantry, lim, -1.0), Error);
}

}  // namespace
