// Feasibility scan and fastest constant speed: against finite differences of the inverse
// kinematics of stepped setpoints, against joint_state() of every setpoint, and against the
// closed-form parabola curvature on a Cartesian machine.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/plan/binding_samples.hpp"
#include "steadyfeed/plan/brent.hpp"
#include "steadyfeed/plan/limit_scan.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/polyline_split.hpp"
#include "steadyfeed/plan/speed_choice.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;

constexpr double inf = std::numeric_limits<double>::infinity();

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

Path circle() {
  return fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45);
}

TEST(Feasibility, MaxSpeedAgreesWithSteppedFiniteDifferences) {
  struct Case {
    const char* name;
    Path path;
    MachineLimits limits;
    LimitKind expected;
  };
  const std::vector<Case> cases = {
      {"circle, joint acceleration",
       circle(),
       {inf, 3000, inf, inf},
       LimitKind::joint_acceleration},
      {"circle, joint velocity", circle(), {100, inf, inf, inf}, LimitKind::joint_velocity},
      {"circle, tool acceleration", circle(), {300, 3000, 1500, 300}, LimitKind::tool_acceleration},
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

TEST(Feasibility, CircleJointAccelerationPeaksSitOnTheCurves) {
  const Path path = circle();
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

TEST(Feasibility, ScanWithRampsMatchesJointStateOfEverySetpoint) {
  const Path path = circle();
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

TEST(Feasibility, SteppingAtMaxSpeedKeepsEveryLimitAndTwoPercentMoreBreaksOne) {
  const LinearDelta delta;
  struct Case {
    const char* name;
    Path path;
    MachineLimits limits;
    double acceleration;
  };
  const std::vector<Case> cases = {
      {"circle, joint acceleration", circle(), {300, 2000, 10000, 1000}, 2000},
      {"circle, tool acceleration", circle(), {300, 3000, 3000, 300}, 1000},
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

TEST(Feasibility, RampsOnlyLowerTheSpeed) {
  const Path path = circle();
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

TEST(Feasibility, CartesianClosedForms) {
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

TEST(Feasibility, ScanReportsViolationsWithLocations) {
  const Path path = circle();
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

TEST(Feasibility, BadLimitsNameTheField) {
  const Path path = circle();
  const LinearDelta delta;
  const char* names[4] = {"max_joint_velocity", "max_joint_acceleration", "max_acceleration",
                          "max_speed"};
  for (int field = 0; field < 4; ++field) {
    for (double bad : {0.0, -1.0, std::nan("")}) {
      MachineLimits lim{300, 3000, 3000, 300};
      double* f[4] = {&lim.max_joint_velocity, &lim.max_joint_acceleration, &lim.max_acceleration,
                      &lim.max_speed};
      *f[field] = bad;
      try {
        max_constant_speed(path, delta, lim, 100.0);
        ADD_FAILURE() << names[field] << " = " << bad << " was accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::config);
        EXPECT_NE(std::string(e.what()).find(names[field]), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_NO_THROW(validate(MachineLimits{inf, inf, inf, inf}));
  EXPECT_THROW(max_constant_speed(path, delta, MachineLimits{}, -1.0), Error);
  EXPECT_THROW(scan(path, delta, {0.0, 100, 1e-3}, MachineLimits{}), Error);
}

TEST(Feasibility, OutsideTheWorkspaceAndBadSettingsThrow) {
  const LinearDelta delta;
  // 300 mm from the centre is beyond the default arms' reach.
  const Path far = fx::parabola_path({{0, 0, 0}, {300, 0, 0}, {300, 10, 0}}, 1.0);
  try {
    max_constant_speed(far, delta, MachineLimits{}, 0.0);
    ADD_FAILURE() << "an unreachable path was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::workspace);
    EXPECT_NE(std::string(e.what()).find("outside the workspace"), std::string::npos) << e.what();
  }
  const Path path = circle();
  ScanSettings bad;
  bad.line_spacing = 0;
  EXPECT_THROW(path_samples(path, delta, bad), Error);
  bad = ScanSettings{};
  bad.blend_samples = 0;
  EXPECT_THROW(path_samples(path, delta, bad), Error);
  EXPECT_THROW(slow_corners(path, delta, MachineLimits{}, -1.0), Error);
  EXPECT_THROW(choose_speed(path, delta, MachineLimits{}, 0.0, 0.0, SpeedPolicy::fixed, 0.0),
               Error);
  EXPECT_THROW(path_samples(Path{}, delta), Error);
}

TEST(Feasibility, SamplesAreOrderedAndDenseEnough) {
  const Path path = circle();
  const auto samples = path_samples(path, LinearDelta{});
  for (std::size_t k = 1; k < samples.size(); ++k) {
    ASSERT_GE(samples[k].where.s, samples[k - 1].where.s - 1e-12) << k;
    ASSERT_LE(samples[k].where.s - samples[k - 1].where.s, 0.5 + 1e-12) << k;
  }
  EXPECT_NEAR(samples.front().where.s, 0.0, 1e-15);
  EXPECT_NEAR(samples.back().where.s, path.length(), 1e-9);
}

// The scanned peaks of every refined quantity (curvature, |J_i t|, |G_i|) on blends from gentle
// to nearly reversing agree with an independent search: 20 000 uniform samples of the blend, then
// a ternary search of 200 steps around the best, with the tangent and curvature computed here.
template <typename K>
void expect_refined_peaks_match_a_dense_search(const K& kin) {
  for (const double degrees : {20.0, 90.0, 150.0, 170.0, 174.5}) {
    const double a = degrees * M_PI / 180;
    const std::vector<Eigen::Vector3d> pts = {
        {-30, 10, 5}, {0, 10, 5}, {30 * std::cos(a), 10 + 30 * std::sin(a), 5}};
    const Path path = fx::parabola_path(pts, 4.0);
    const std::vector<PathSample> samples = path_samples(path, kin);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const Segment<double>& seg = path.segment(i);
      if (seg.kind == SegmentKind::line) continue;
      const auto quantity = [&](double u, int q) {
        const auto jet = seg.jet(u);
        const double speed = jet.first.norm();
        const Eigen::Vector3d t = jet.first / speed;
        const Eigen::Vector3d k = (jet.second - jet.second.dot(t) * t) / (speed * speed);
        Eigen::Vector3d jt, g;
        EXPECT_EQ(kin.tangent_terms(jet.point, t, k, jt, g), KinematicsStatus::ok);
        return q == 0 ? k.norm() : q <= 3 ? std::fabs(jt(q - 1)) : std::fabs(g(q - 4));
      };
      for (int q = 0; q < 7; ++q) {
        constexpr int n = 20000;
        int best = 0;
        for (int j = 1; j <= n; ++j) {
          if (quantity(static_cast<double>(j) / n, q) > quantity(static_cast<double>(best) / n, q))
            best = j;
        }
        double lo = std::max(0, best - 1) / static_cast<double>(n);
        double hi = std::min(n, best + 1) / static_cast<double>(n);
        for (int step = 0; step < 200; ++step) {
          const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
          (quantity(m1, q) < quantity(m2, q) ? lo : hi) =
              quantity(m1, q) < quantity(m2, q) ? m1 : m2;
        }
        const double reference = std::max({quantity(lo, q), quantity(0.0, q), quantity(1.0, q)});
        double scanned = 0;
        for (const PathSample& p : samples) {
          if (p.where.segment != i) continue;
          scanned = std::max(scanned, q == 0   ? p.curvature.norm()
                                      : q <= 3 ? std::fabs(p.jt(q - 1))
                                               : std::fabs(p.g(q - 4)));
        }
        EXPECT_NEAR(scanned, reference, 1e-10 * reference) << degrees << " degrees, quantity " << q;
      }
    }
  }
}

TEST(Feasibility, RefinedPeaksMatchADenseSearch) {
  expect_refined_peaks_match_a_dense_search(LinearDelta{});
  expect_refined_peaks_match_a_dense_search(Cartesian{});
}

// The peak search on functions with a known maximum: curvature-like peaks 1 / (1 + d^2)^1.5,
// d = (u - c) / width, from the narrowest a blend can have to flat, centred on a grid point or
// between grid points or one grid step from the bracket's end, started from a 64-interval grid.
TEST(Feasibility, PeakSearchFindsKnownMaxima) {
  for (const double width : {1.0, 0.1, 0.04, 0.01}) {
    for (const double centre : {0.5, 0.51, 0.4937, 0.25 + 0.9 / 64}) {
      int calls = 0;
      const auto f = [&](double u) {
        ++calls;
        const double d = (u - centre) / width;
        return 1 / std::pow(1 + d * d, 1.5);
      };
      const double h = 1.0 / 64, j = std::round(centre / h);
      const detail::Probe left{(j - 1) * h, f((j - 1) * h)}, mid{j * h, f(j * h)},
          right{(j + 1) * h, f((j + 1) * h)};
      calls = 0;
      const double u =
          detail::refine_maximum(f, left, mid, right, ScanSettings{}.refine_iterations);
      EXPECT_NEAR(u, centre, 3 * detail::refine_tolerance) << width << " " << centre;
      EXPECT_NEAR(f(u), 1.0, 1e-10) << width << " " << centre;
      EXPECT_LE(calls, 12) << "a smooth peak should take a handful of calls: " << width;
    }
  }
  // The cap on calls holds even for a function that gives parabolas nothing to work with.
  int calls = 0;
  const auto steps = [&](double u) {
    ++calls;
    return -std::floor(std::fabs(u - 0.3) * 1e6);
  };
  detail::refine_maximum(steps, {0.2, steps(0.2)}, {0.3, steps(0.3)}, {0.4, steps(0.4)}, 5);
  EXPECT_LE(calls, 3 + 5);
}

TEST(Feasibility, SlowCornersBecomeStops) {
  // Three corners of different sharpness.
  const std::vector<Eigen::Vector3d> pts = {
      {0, 0, 0}, {10, 0, 0}, {20, 1, 0}, {10, 4, 0}, {20, 6, 0}};
  const Path path = fx::parabola_path(pts, 0.5);
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, inf};
  const auto speeds = corner_speeds(path, gantry, lim);
  ASSERT_EQ(speeds.size(), 3u);
  // Closed form per corner: sqrt(a_max / kappa_peak).
  for (const CornerSpeed& c : speeds) {
    const CornerReport& rep = path.corners()[static_cast<std::size_t>(c.corner)];
    const double kappa =
        std::tan(rep.turning_angle / 2) / (rep.delta * std::cos(rep.turning_angle / 2));
    EXPECT_NEAR(c.max.speed, std::sqrt(1000 / kappa), 1e-9 * c.max.speed) << c.vertex;
  }
  std::vector<double> sorted;
  for (const CornerSpeed& c : speeds) sorted.push_back(c.max.speed);
  std::sort(sorted.begin(), sorted.end());
  const double floor = 0.5 * (sorted[0] + sorted[1]);
  const auto stops = slow_corners(path, gantry, lim, floor);
  ASSERT_EQ(stops.size(), 1u);
  const auto slowest =
      std::min_element(speeds.begin(), speeds.end(),
                       [](const auto& a, const auto& b) { return a.max.speed < b.max.speed; });
  EXPECT_EQ(stops[0], slowest->vertex);

  const SpeedChoice fixed = choose_speed(path, gantry, lim, 1e4, 0.0, SpeedPolicy::fixed, floor);
  EXPECT_EQ(fixed.speed, 1e4);
  EXPECT_FALSE(fixed.feasible);
  EXPECT_EQ(fixed.stop_vertices, stops);
  const SpeedChoice best =
      choose_speed(path, gantry, lim, 1e4, 0.0, SpeedPolicy::max_feasible, floor);
  EXPECT_TRUE(best.lowered);
  EXPECT_TRUE(best.feasible);
  EXPECT_NEAR(best.speed, sorted[1], 1e-9 * sorted[1]);  // the slow corner is left out
  const SpeedChoice slow = choose_speed(path, gantry, lim, 1.0, 0.0, SpeedPolicy::max_feasible, 0);
  EXPECT_FALSE(slow.lowered);
  EXPECT_EQ(slow.speed, 1.0);

  const auto runs = split_at_vertices(pts, stops);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].back(), pts[stops[0]]);
  EXPECT_EQ(runs[1].front(), pts[stops[0]]);
  EXPECT_EQ(runs[0].size() + runs[1].size(), pts.size() + 1);
  // Rebuilt runs: every remaining corner is above the floor.
  for (const auto& run : runs) {
    const Path p = fx::parabola_path(run, 0.5);
    EXPECT_TRUE(slow_corners(p, gantry, lim, floor).empty());
  }
  EXPECT_THROW(split_at_vertices(pts, {0}), Error);
  EXPECT_THROW(split_at_vertices(pts, {4}), Error);
}

// With ramps, choose_speed() skips the corner speeds when the whole path's bound already
// reaches the floor; its stops and its speed must still equal slow_corners() and
// max_constant_speed() computed in full, for floors below, among and above the corners' speeds.
TEST(Feasibility, SpeedChoiceWithRampsMatchesTheFullComputation) {
  // A gentle corner 12 mm from the start, which the ramp-up passes below the corner's own speed;
  // a ramp acceleration close to the limit leaves the blend little for its curvature there. A
  // sharper corner (30 degrees) far from both ends, which no ramp reaches.
  const double a = 20 * M_PI / 180, b = 50 * M_PI / 180;
  const Eigen::Vector3d v1(12, 0, 0), v2 = v1 + 40 * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  const std::vector<Eigen::Vector3d> pts = {
      {0, 0, 0}, v1, v2, v2 + 40 * Eigen::Vector3d(std::cos(b), std::sin(b), 0)};
  const Path path = fx::parabola_path(pts, 5.0);
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, inf};
  constexpr double ramp = 990;  // [mm/s^2]
  std::vector<double> corners;
  for (const CornerSpeed& c : corner_speeds(path, gantry, lim)) corners.push_back(c.max.speed);
  ASSERT_EQ(corners.size(), 2u);
  std::sort(corners.begin(), corners.end());
  const double whole = max_constant_speed(path, gantry, lim, ramp).speed;
  ASSERT_LT(whole, corners[0]);  // the ramp binds below every corner's own speed
  for (const double floor : {0.0, 0.5 * whole, whole, 0.5 * (whole + corners[0]),
                             0.5 * (corners[0] + corners[1]), 2 * corners[1]}) {
    const SpeedChoice c =
        choose_speed(path, gantry, lim, 1e4, ramp, SpeedPolicy::max_feasible, floor);
    EXPECT_EQ(c.stop_vertices, slow_corners(path, gantry, lim, floor)) << floor;
    if (c.stop_vertices.empty()) {
      EXPECT_EQ(c.max.speed, whole) << floor;
    }
  }
}

// choose_speed() leaves out the blends of a Cartesian machine that cannot bind; its result must
// still be exactly max_constant_speed()'s over every sample (speed, limit, joint and place), on
// random walks with gentle and sharp corners, with and without ramps, for limits that bind at
// corners, on ramps or on the axes.
TEST(Feasibility, PrunedSpeedChoiceEqualsTheFullScan) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> edge(0.3, 12.0), gentle(2.0, 30.0), sharp(60.0, 150.0),
      pick(0.0, 1.0);
  const Cartesian gantry;
  const std::vector<MachineLimits> limits = {
      {inf, inf, 1000, inf}, {300, 3000, 2000, 400}, {50, 800, inf, inf}, {inf, inf, 5e4, 120}};
  std::size_t pruned = 0;
  for (int trial = 0; trial < 24; ++trial) {
    std::vector<Eigen::Vector3d> pts;
    Eigen::Vector3d p(0, 0, 0.3);
    double heading = 0;
    for (int k = 0; k < 60; ++k) {
      pts.push_back(p);
      p += edge(rng) * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
      heading +=
          (pick(rng) < 0.5 ? -1 : 1) * (pick(rng) < 0.1 ? sharp(rng) : gentle(rng)) * M_PI / 180;
    }
    const Path path = fx::parabola_path(pts, 0.5);
    const MachineLimits& lim = limits[static_cast<std::size_t>(trial) % limits.size()];
    for (const double ramp : {0.0, 300.0, 1900.0}) {
      if (ramp > lim.max_acceleration) continue;
      const MaxSpeedResult full = max_constant_speed(path, gantry, lim, ramp);
      const SpeedChoice c =
          choose_speed(path, gantry, lim, 1e4, ramp, SpeedPolicy::max_feasible, 0.0);
      EXPECT_EQ(c.max.speed, full.speed) << trial << " " << ramp;
      EXPECT_EQ(c.max.binding, full.binding) << trial << " " << ramp;
      EXPECT_EQ(c.max.joint, full.joint) << trial << " " << ramp;
      EXPECT_EQ(c.max.where.segment, full.where.segment) << trial << " " << ramp;
      EXPECT_EQ(c.max.where.u, full.where.u) << trial << " " << ramp;
      EXPECT_EQ(c.max.where.s, full.where.s) << trial << " " << ramp;
      const ScanSettings scan;
      pruned += path_samples(path, gantry).size() -
                detail::bound_samples(path, gantry, scan, lim, ramp).size();
    }
  }
  EXPECT_GT(pruned, 0u) << "no blend was ever left out: the test would not see a wrong floor";
}

// The floor under a blend's bounds uses its peak curvature, in closed form; every sample of the
// blend must have a curvature at or below it, and the densest of them must come within 1e-9.
TEST(Feasibility, ParabolaPeakCurvatureIsTheLargestOnTheBlend) {
  for (const double degrees : {5.0, 45.0, 90.0, 135.0, 175.0}) {
    const double a = degrees * M_PI / 180;
    for (const double second : {1.0, 0.4}) {  // edges of 10 mm, or a 4 mm one that caps the blend
      const std::vector<Eigen::Vector3d> pts = {
          {-10, 0, 0}, {0, 0, 0}, {10 * second * std::cos(a), 10 * second * std::sin(a), 0}};
      const Path path = fx::parabola_path(pts, 3.0);
      for (std::size_t i = 0; i < path.size(); ++i) {
        const Segment<double>& seg = path.segment(i);
        if (seg.kind != SegmentKind::parabola) continue;
        const double peak = detail::parabola_peak_curvature(seg);
        double densest = 0;
        for (int j = 0; j <= 100000; ++j) {
          const auto jet = seg.jet(j / 100000.0);
          const double k = jet.first.cross(jet.second).norm() / std::pow(jet.first.norm(), 3);
          EXPECT_LE(k, peak * (1 + 1e-12)) << degrees;
          densest = std::max(densest, k);
        }
        EXPECT_NEAR(densest, peak, 1e-9 * peak) << degrees << " " << second;
      }
    }
  }
}

// A blend may leave a Cartesian machine's travel between its sampled ends and middle when its
// vertex lies outside: here x reaches 10.045 mm at u = 0.75 against a limit of 10 mm while
// u = 0, 1/2, 1 are inside. choose_speed() must then sample that blend and report the
// workspace error as the full scan does, even though a sharper corner binds elsewhere.
TEST(Feasibility, PrunedSpeedChoiceStillSeesABlendLeavingTheTravel) {
  const double turn = 110 * M_PI / 180;
  const Eigen::Vector3d v1(10.3, 0, 0);
  const Eigen::Vector3d v2 = v1 + 5 * Eigen::Vector3d(std::cos(turn), std::sin(turn), 0);
  const Eigen::Vector3d v3 = v2 + Eigen::Vector3d(0, 8, 0), v4 = v3 + Eigen::Vector3d(1, -6, 0);
  const Path path = fx::parabola_path({{0, 0, 0}, v1, v2, v3, v4}, 1.0);
  const Cartesian gantry(Eigen::Vector3d::Constant(-100), Eigen::Vector3d(10, 100, 100));
  const MachineLimits lim{inf, inf, 1000, inf};
  ASSERT_EQ(path.segment(1).kind, SegmentKind::parabola);
  EXPECT_LE(path.segment(1).point(0.5).x(), 10.0);
  EXPECT_GT(path.segment(1).point(0.75).x(), 10.0);
  const auto kind_of = [](const auto& call) {
    try {
      call();
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::usage;  // no error at all
  };
  EXPECT_EQ(kind_of([&] { max_constant_speed(path, gantry, lim, 0.0); }), ErrorKind::workspace);
  EXPECT_EQ(kind_of([&] { choose_speed(path, gantry, lim, 10.0, 0.0, SpeedPolicy::fixed, 0.0); }),
            ErrorKind::workspace);
}

}  // namespace
