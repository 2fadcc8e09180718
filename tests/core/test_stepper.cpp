// The per-tick stepper: ripple, drift, ramps, end point, fenceposts; every distance is measured
// from the geometry, independently of the stepper's own arc length.
#include <gtest/gtest.h>

#include <cstdio>
#include <utility>

#include "steadyfeed/plan/checks.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;

struct RippleCase {
  const char* name;
  std::vector<Eigen::Vector3d> points;
  double delta, speed;
};

std::vector<RippleCase> exact_cases() {
  return {
      {"four points 5 mm/s", fx::four_points(), 1.0, 5.0},
      {"four points 10 mm/s", fx::four_points(), 1.0, 10.0},
      {"four points 20 mm/s", fx::four_points(), 1.0, 20.0},
      {"72-gon circle 5 mm/s", fx::polygon_circle(72, 20.0), 0.45, 5.0},
      {"72-gon circle 20 mm/s", fx::polygon_circle(72, 20.0), 0.45, 20.0},
      {"spiral 2000 x 0.1 mm 20 mm/s", fx::spiral(2000, 0.1), 0.45, 20.0},
      {"150 degree corners 20 mm/s", fx::zigzag(40, 150.0, 2.0), 0.2, 20.0},
  };
}

TEST(Stepper, ExactModeRippleBelow1e9) {
  for (const auto& c : exact_cases()) {
    const Path path = fx::parabola_path(c.points, c.delta);
    const MotionSettings m{c.speed, 100.0, 1e-3};
    const auto sps = fx::run_all(path, m, StepperMode::exact);
    const Stepper probe(path, m, StepperMode::exact);
    const double r = fx::ripple(path, sps, m, probe.profile());
    std::printf("exact ripple %-32s %.3e\n", c.name, r);
    EXPECT_LE(r, 1e-9) << c.name;
  }
}

TEST(Stepper, TaylorModeRippleBelowPaper) {
  // The paper reports 0.14 %, 0.27 %, 0.22 % at 5, 10, 20 mm/s on its four-point path.
  const Path path = fx::parabola_path(fx::four_points(), 1.0);
  const double paper[] = {0.14, 0.27, 0.22};
  int i = 0;
  for (double v : {5.0, 10.0, 20.0}) {
    const MotionSettings m{v, 100.0, 1e-3};
    const auto sps = fx::run_all(path, m, StepperMode::taylor);
    const Stepper probe(path, m, StepperMode::taylor);
    const double r = fx::ripple(path, sps, m, probe.profile());
    std::printf("taylor ripple %4.0f mm/s: %.4f %% (paper %.2f %%)\n", v, 100 * r, paper[i++]);
    EXPECT_LT(r, 0.003);
    EXPECT_GT(r, 0.0);  // the Taylor stepper is approximate: a zero here would mean no check
  }
}

TEST(Stepper, EndsAtTheLastPointAtRest) {
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    for (const auto& c : exact_cases()) {
      const Path path = fx::parabola_path(c.points, c.delta);
      const auto sps = fx::run_all(path, {c.speed, 100.0, 1e-3}, mode);
      const Setpoint& last = sps.back();
      EXPECT_LE((last.position - c.points.back()).norm(), 1e-9) << c.name;
      EXPECT_EQ(last.speed, 0.0);
      EXPECT_EQ(last.velocity.norm(), 0.0);
      EXPECT_EQ(sps.front().position, c.points.front());
      EXPECT_EQ(sps.front().speed, 0.0);
      // Time advances by exactly one period per setpoint.
      for (std::size_t k = 0; k < sps.size(); ++k)
        ASSERT_EQ(sps[k].tick, static_cast<std::int64_t>(k));
    }
  }
}

TEST(Stepper, RampsKeepTangentialAccelerationWithinLimit) {
  const Path path = fx::parabola_path(fx::four_points(), 1.0);
  for (double v : {5.0, 20.0, 60.0}) {
    const MotionSettings m{v, 100.0, 1e-3};
    const auto sps = fx::run_all(path, m, StepperMode::exact);
    // Reported tangential acceleration.
    for (const auto& sp : sps) ASSERT_LE(std::fabs(sp.tangential_acceleration), 100.0 * (1 + 1e-9));
    // Measured: second differences of the independently measured distance.
    std::vector<long double> s{0};
    for (std::size_t k = 1; k < sps.size(); ++k)
      s.push_back(s.back() + fx::travelled(path, sps[k - 1], sps[k]));
    for (std::size_t k = 1; k + 1 < s.size(); ++k) {
      const long double acc = (s[k + 1] - 2 * s[k] + s[k - 1]) / (1e-6L);
      ASSERT_LE(std::fabs(static_cast<double>(acc)), 100.0 * (1 + 1e-6)) << "tick " << k;
    }
    // Speed never above cruise speed.
    for (std::size_t k = 0; k + 1 < s.size(); ++k)
      ASSERT_LE(static_cast<double>((s[k + 1] - s[k]) / 1e-3L), v * (1 + 1e-9)) << k;
  }
}

TEST(Stepper, ShortPathUsesATriangle) {
  // 1 mm at 20 mm/s and 100 mm/s^2 needs 4 mm of ramps: the peak stays below cruise.
  const Path path = fx::parabola_path({{0, 0, 0}, {1, 0, 0}}, 1.0);
  const MotionSettings m{20.0, 100.0, 1e-3};
  const Stepper stepper(path, m, StepperMode::exact);
  EXPECT_FALSE(stepper.profile().reaches_cruise());
  EXPECT_LE(stepper.profile().peak_speed(), std::sqrt(100.0 * 1.0) * (1 + 1e-12));
  const auto sps = fx::run_all(path, m, StepperMode::exact);
  double vmax = 0;
  for (const auto& sp : sps) vmax = std::max(vmax, sp.speed);
  EXPECT_LT(vmax, 20.0);
  EXPECT_EQ(sps.back().position, Eigen::Vector3d(1, 0, 0));
  for (const auto& sp : sps) ASSERT_LE(std::fabs(sp.tangential_acceleration), 100.0 * (1 + 1e-9));
}

TEST(Stepper, ProfileFencePosts) {
  const MotionSettings m{10.0, 100.0, 1e-3};
  const TrapezoidProfile<double> p(50.0, m);
  // Before start, at 0, at the phase boundaries, at the end, after it.
  EXPECT_EQ(p.at(-1).s, 0.0);
  EXPECT_EQ(p.at(0).v, 0.0);
  EXPECT_NEAR(p.at(p.cruise_begin()).v, 10.0, 1e-12);
  EXPECT_NEAR(p.at(p.cruise_begin()).s, 0.5, 1e-12);  // v^2 / 2a
  EXPECT_NEAR(p.at(p.cruise_end()).v, 10.0, 1e-12);
  EXPECT_EQ(p.at(p.duration()).s, 50.0);
  EXPECT_EQ(p.at(p.duration() + 1).v, 0.0);
  EXPECT_EQ(p.at_tick(p.ticks()).s, 50.0);
  // Whole ticks, and no faster than the plain trapezoid by more than two periods.
  EXPECT_NEAR(p.duration(), static_cast<double>(p.ticks()) * 1e-3, 1e-12);
  const double plain = 2 * 10.0 / 100.0 + (50.0 - 1.0) / 10.0;
  EXPECT_GE(p.duration(), plain - 1e-12);
  EXPECT_LT(p.duration(), plain + 1e-3);
  // Continuity across the phase boundaries.
  for (double t : {p.cruise_begin(), p.cruise_end()}) {
    EXPECT_NEAR(p.at(t - 1e-9).s, p.at(t + 1e-9).s, 1e-7);
    EXPECT_NEAR(p.at(t - 1e-9).v, p.at(t + 1e-9).v, 1e-6);
  }
  EXPECT_LE(p.deceleration(), 100.0);
}

TEST(Stepper, HandOversAreContinuous) {
  // Consecutive setpoints stay v Ts apart across every segment joint, in both modes.
  const Path path = fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45);
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    const MotionSettings m{20.0, 100.0, 1e-3};
    const auto sps = fx::run_all(path, m, mode);
    const Stepper probe(path, m, mode);
    std::size_t handovers = 0;
    for (std::size_t k = 0; k + 1 < sps.size(); ++k) {
      if (sps[k].segment == sps[k + 1].segment) continue;
      ++handovers;
      if (sps[k].t < probe.profile().cruise_begin() || sps[k + 1].t > probe.profile().cruise_end())
        continue;
      const double ds = static_cast<double>(fx::travelled(path, sps[k], sps[k + 1]));
      EXPECT_NEAR(ds / 0.02, 1.0, mode == StepperMode::exact ? 1e-9 : 3e-3) << k;
    }
    EXPECT_GE(handovers, 140u);
    // u = 0 and 1 of segments: every setpoint's u is in [0, 1] and its position on its segment.
    for (const auto& sp : sps) {
      ASSERT_GE(sp.u, 0.0);
      ASSERT_LE(sp.u, 1.0);
      ASSERT_LE((path.segment(sp.segment).point(sp.u) - sp.position).norm(), 1e-12);
    }
  }
}

TEST(Stepper, OutputsMatchFiniteDifferencesOfPositions) {
  // Away from jumps in acceleration (phase boundaries, segment joints) central differences of
  // the positions agree with the reported velocity and acceleration to O(Ts^2).
  const Path path = fx::parabola_path(fx::four_points(), 1.0);
  const MotionSettings m{10.0, 100.0, 1e-3};
  const auto sps = fx::run_all(path, m, StepperMode::exact);
  const Stepper probe(path, m, StepperMode::exact);
  const double t1 = probe.profile().cruise_begin(), t2 = probe.profile().cruise_end();
  std::size_t checked = 0;
  for (std::size_t k = 1; k + 1 < sps.size(); ++k) {
    const double t = sps[k].t;
    if (std::fabs(t - t1) < 2e-3 || std::fabs(t - t2) < 2e-3) continue;
    if (sps[k - 1].segment != sps[k + 1].segment) continue;
    const Eigen::Vector3d v = (sps[k + 1].position - sps[k - 1].position) / 2e-3;
    const Eigen::Vector3d a =
        (sps[k + 1].position - 2 * sps[k].position + sps[k - 1].position) / 1e-6;
    ASSERT_LE((v - sps[k].velocity).norm(), 1e-3) << k;
    ASSERT_LE((a - sps[k].acceleration).norm(), 1e-2 * (1 + sps[k].acceleration.norm())) << k;
    ++checked;
  }
  EXPECT_GT(checked, 7000u);
}

// Velocity v t and acceleration a t + v^2 k of setpoint `sp` on blend `seg`, in long double: the
// unit tangent t and curvature vector k from the blend's control points e0, 0, e2 about its
// vertex (as the path holds it) at the setpoint's u.
template <typename S>
std::pair<Eigen::Matrix<long double, 3, 1>, Eigen::Matrix<long double, 3, 1>> blend_motion(
    const Segment<S>& seg, const BasicSetpoint<S>& sp) {
  using V = Eigen::Matrix<long double, 3, 1>;
  const V e0 = seg.e0().template cast<long double>(), e2 = seg.e2().template cast<long double>();
  const long double u = sp.u, v = sp.speed, a = sp.tangential_acceleration;
  const V first = 2 * (u * e2 - (1 - u) * e0), second = 2 * (e0 + e2);
  const V t = first / first.norm();
  const V k = (second - second.dot(t) * t) / first.squaredNorm();
  return {v * t, a * t + v * v * k};
}

// On a fitted blend the exact stepper takes 1/|b'| from the fit's du/ds instead of a square
// root: velocity and acceleration must still be v t and a t + v^2 k, the unit tangent t and
// the curvature vector k computed here in long double from the blend's control points at the
// setpoint's u. Paths of flat blends: the 72-gon at 20 and 80 mm/s, and the spiral (1998
// blends between 1999 short lines). Ramps included, so the tangential part is checked too.
TEST(Stepper, FittedBlendsKeepTheirVelocityAndAccelerationExact) {
  struct Case {
    Path path;
    double speed;
  };
  const Case cases[] = {{fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45), 20.0},
                        {fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45), 80.0},
                        {fx::parabola_path(fx::spiral(2000, 0.1), 0.45), 20.0}};
  for (const Case& c : cases) {
    const MotionSettings m{c.speed, 500.0, 1e-3};
    std::size_t checked = 0;
    for (const Setpoint& sp : fx::run_all(c.path, m, StepperMode::exact)) {
      if (!c.path.has_inverse(sp.segment)) continue;
      const auto [velocity, acceleration] = blend_motion(c.path.segment(sp.segment), sp);
      ASSERT_LE((sp.velocity.cast<long double>() - velocity).norm(), 1e-11L * (1 + sp.speed))
          << sp.tick;
      ASSERT_LE((sp.acceleration.cast<long double>() - acceleration).norm(),
                1e-10L * (1 + acceleration.norm()))
          << sp.tick;
      ++checked;
    }
    EXPECT_GT(checked, 500u) << c.speed;
  }
}

TEST(Stepper, RefusesBadSettingsWithTheirStatus) {
  const Path path = fx::parabola_path(fx::four_points(), 1.0);
  const std::pair<MotionSettings, TickStatus> cases[] = {
      {MotionSettings{0, 100, 1e-3}, TickStatus::invalid_speed},
      {MotionSettings{-1, 100, 1e-3}, TickStatus::invalid_speed},
      {MotionSettings{std::nan(""), 100, 1e-3}, TickStatus::invalid_speed},
      {MotionSettings{10, 0, 1e-3}, TickStatus::invalid_acceleration},
      {MotionSettings{10, -5, 1e-3}, TickStatus::invalid_acceleration},
      {MotionSettings{10, 100, 0}, TickStatus::invalid_servo_period},
      {MotionSettings{10, 100, -1e-3}, TickStatus::invalid_servo_period},
      // Positive but absurd: the tick count would overflow (found by fuzz_path).
      {MotionSettings{4.9e-324, 100, 1e-3}, TickStatus::too_many_ticks},
      {MotionSettings{10, 100, 1e-300}, TickStatus::too_many_ticks},
  };
  for (const auto& [m, expected] : cases) {
    EXPECT_EQ(Stepper::check(path, m), expected) << m.speed << " " << m.servo_period;
    Stepper stepper(path, m);
    EXPECT_EQ(stepper.status(), expected);
    EXPECT_TRUE(stepper.done());
    Setpoint sp;
    sp.s = -1;
    EXPECT_EQ(stepper.step(sp), expected);
    EXPECT_EQ(sp.s, -1) << "a refused stepper wrote a setpoint";
    EXPECT_THROW(require_steppable(path, m), Error);
  }
  EXPECT_EQ(Stepper::check(Path(), MotionSettings{}), TickStatus::empty_path);
  EXPECT_THROW(require_steppable(Path(), MotionSettings{}), Error);
  EXPECT_NO_THROW(require_steppable(path, MotionSettings{}));
  EXPECT_EQ(Stepper(path, MotionSettings{}).status(), TickStatus::working);
}

// The status convention: working on every tick but the last, finished on the end point, and
// finished again (with the end point) on every call after it; reset() starts over.
TEST(Stepper, StatusIsWorkingUntilTheEndPointThenFinished) {
  const Path path = fx::parabola_path(fx::four_points(), 1.0);
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Stepper stepper(path, MotionSettings{20, 200, 1e-3}, mode);
    Setpoint sp;
    std::int64_t working = 0;
    TickStatus status;
    while ((status = stepper.step(sp)) == TickStatus::working) {
      EXPECT_FALSE(stepper.done());
      ++working;
    }
    EXPECT_EQ(status, TickStatus::finished);
    EXPECT_EQ(working + 1, stepper.setpoint_count());
    EXPECT_EQ(sp.position, path.end_point());
    EXPECT_TRUE(stepper.done());
    EXPECT_EQ(stepper.step(sp), TickStatus::finished);
    EXPECT_EQ(sp.position, path.end_point());
    EXPECT_EQ(sp.speed, 0.0);
    stepper.reset();
    EXPECT_EQ(stepper.step(sp), TickStatus::working);
    EXPECT_EQ(sp.position, path.start_point());
  }
}

TEST(Stepper, FloatInstantiationRuns) {
  const BasicPath<float> path = fx::parabola_path(fx::four_points(), 1.0).cast<float>();
  const MotionSettings m{10.0, 100.0, 1e-3};
  BasicStepper<float> stepper(path, m, StepperMode::exact);
  BasicSetpoint<float> sp, prev;
  double worst = 0;
  std::int64_t k = 0;
  const auto& prof = stepper.profile();
  while (!stepper.done()) {
    ASSERT_FALSE(is_error(stepper.step(sp)));
    ASSERT_TRUE(sp.position.allFinite());
    if (k > 0 && prev.t >= prof.cruise_begin() && sp.t <= prof.cruise_end() &&
        prev.segment == sp.segment && path.segment(sp.segment).kind == SegmentKind::line) {
      const double ds = (sp.position - prev.position).cast<double>().norm();
      worst = std::max(worst, std::fabs(ds / 0.01 - 1));
    }
    prev = sp;
    ++k;
  }
  std::printf("float exact-mode ripple on the four-point path at 10 mm/s: %.3e\n", worst);
  EXPECT_LT(worst, 1e-2);
  EXPECT_LE((sp.position - Eigen::Vector3f(60, 20, 0)).norm(), 1e-5f);
}

// Float paths: their fits serve u but have no rate (ArcLengthInverse::has_rate), so velocity
// and acceleration on a fitted float blend keep float's own accuracy, about 1e-7, against v t
// and a t + v^2 k in long double at the setpoint's u. Taking the fit's rate instead gave 1e-4.
TEST(Stepper, FloatFittedBlendsKeepFloatAccuracy) {
  for (const auto& points : {fx::four_points(), fx::polygon_circle(72, 20.0)}) {
    const BasicPath<float> path = fx::parabola_path(points, 1.0).cast<float>();
    const MotionSettings m{20.0, 500.0, 1e-3};
    BasicStepper<float> stepper(path, m, StepperMode::exact);
    BasicSetpoint<float> sp;
    std::size_t checked = 0;
    double worst_v = 0, worst_a = 0;
    while (!stepper.done()) {
      ASSERT_FALSE(is_error(stepper.step(sp)));
      if (!path.has_inverse(sp.segment)) continue;
      const auto [velocity, acceleration] = blend_motion(path.segment(sp.segment), sp);
      worst_v = std::max(worst_v,
                         static_cast<double>((sp.velocity.cast<long double>() - velocity).norm() /
                                             (1 + static_cast<long double>(sp.speed))));
      worst_a = std::max(
          worst_a, static_cast<double>((sp.acceleration.cast<long double>() - acceleration).norm() /
                                       (1 + acceleration.norm())));
      ++checked;
    }
    EXPECT_GT(checked, 50u) << points.size() << " points";
    EXPECT_LE(worst_v, 1e-6) << points.size() << " points";
    EXPECT_LE(worst_a, 1e-6) << points.size() << " points";
  }
}

// The trapezoid written out independently of TrapezoidProfile::at, from its phase times.
double trapezoid_s(const TrapezoidProfile<double>& p, double t) {
  const double t1 = p.cruise_begin(), t2 = p.cruise_end(), T = p.duration();
  if (t <= 0) return 0;
  if (t >= T) return p.length();
  if (t < t1) return 0.5 * p.acceleration() * t * t;
  const double s1 = 0.5 * p.acceleration() * t1 * t1;
  if (t <= t2) return s1 + p.peak_speed() * (t - t1);
  const double dt = t - t2;
  return s1 + p.peak_speed() * (t2 - t1) + p.peak_speed() * dt - 0.5 * p.deceleration() * dt * dt;
}

TEST(Stepper, NoDriftOverOneHour) {
  // 242 laps of a 100 x 50 mm rectangle with 1 mm blends: over 72 m, more than an hour at 20 mm/s.
  std::vector<Eigen::Vector3d> pts{{0, 0, 0}};
  for (int lap = 0; lap < 242; ++lap) {
    pts.emplace_back(100, 0, 0);
    pts.emplace_back(100, 50, 0);
    pts.emplace_back(0, 50, 0);
    pts.emplace_back(0, 0, 0);
  }
  const Path path = fx::parabola_path(pts, 1.0);
  // Segment starts measured independently: exact line lengths, quadrature for blends.
  std::vector<long double> start{0};
  for (std::size_t i = 0; i < path.size(); ++i)
    start.push_back(start.back() + fx::segment_distance(path.segment(i), 0, 1));
  const MotionSettings m{20.0, 100.0, 1e-3};
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Stepper stepper(path, m, mode);
    ASSERT_GE(stepper.setpoint_count(), 3600000);
    Setpoint sp;
    double worst = 0;
    std::int64_t k = 0;
    while (!stepper.done()) {
      ASSERT_FALSE(is_error(stepper.step(sp)));
      const auto& seg = path.segment(sp.segment);
      long double s_geom;
      if (seg.kind == SegmentKind::line) {
        long double d2 = 0;
        for (int c = 0; c < 3; ++c) {
          const long double x = static_cast<long double>(sp.position(c)) - seg.p0(c);
          d2 += x * x;
        }
        s_geom = start[sp.segment] + std::sqrt(d2);
      } else if (k % 16 == 0) {
        s_geom = start[sp.segment] + fx::segment_distance(seg, 0, sp.u);
      } else {
        ++k;
        continue;
      }
      const double drift = static_cast<double>(
          std::fabs(s_geom - trapezoid_s(stepper.profile(), static_cast<double>(k) * 1e-3)));
      worst = std::max(worst, drift);
      ++k;
    }
    std::printf("%s mode: %lld ticks, largest |s_k - s_exact(t_k)| = %.3e mm\n",
                mode == StepperMode::exact ? "exact" : "taylor", static_cast<long long>(k), worst);
    // Measured over the hour: exact 1.1e-9 mm; Taylor 4.3e-2 mm, growing linearly with time
    // (about 1.2e-5 mm/s: the Taylor step's truncation error accumulates, nothing takes it
    // back). The bounds leave margins of about 9x and 15 %: a Taylor stepper that drifts by the
    // default corner tolerance (0.05 mm) in an hour fails.
    const bool exact = mode == StepperMode::exact;
    EXPECT_LE(worst, exact ? 1e-8 : 0.05) << (exact ? "exact" : "taylor");
  }
}

}  // namespace
