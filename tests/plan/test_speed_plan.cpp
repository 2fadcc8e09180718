// The speed profile of a run (feed_planner.hpp, run_speed_plan.hpp) and the stepper on it:
// closed-form cases, fenceposts, and random runs whose limits are measured by finite
// differences of the stepped positions, not by the planner's own numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/binding_samples.hpp"
#include "steadyfeed/plan/feed_planner.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/plan/run_speed_plan.hpp"

namespace {

using namespace steadyfeed;

// Random cases per sweep; STEADYFEED_LONG_TESTS multiplies it for long runs.
int sweep_count(int base) {
  const char* env = std::getenv("STEADYFEED_LONG_TESTS");
  return env ? base * std::max(1, std::atoi(env)) : base;
}

// Every tick of `profile` (s, v) in order.
std::vector<PiecewiseProfile<double>::State> ticks_of(const PlannedProfile& profile) {
  const PiecewiseProfile<double> view = profile.view();
  std::vector<PiecewiseProfile<double>::State> out;
  std::size_t cursor = 0;
  for (std::int64_t k = 0; k <= view.ticks(); ++k) out.push_back(view.at_tick(k, cursor));
  return out;
}

TEST(FeedPlanner, SlowStretchBetweenTwoFastOnesInClosedForm) {
  // 10 mm at 40, 0.5 mm at 10, 10 mm at 40, all at 1000 mm/s^2: up to 40 in 0.8 mm, down to 10
  // in (40^2 - 10^2) / 2000 = 0.75 mm ending where the slow stretch begins, through it at 10,
  // up again in 0.75 mm, and down to rest in the last 0.8 mm.
  const PlannedProfile p = plan_profile({{10, 40, 1000}, {0.5, 10, 1000}, {10, 40, 1000}}, 1e-3);
  ASSERT_EQ(p.pieces.size(), 7u);
  const double s0[7] = {0, 0.8, 9.25, 10, 10.5, 11.25, 19.7};
  const double v0[7] = {0, 40, 40, 10, 10, 40, 40};
  const double a0[7] = {1000, 0, -1000, 0, 1000, 0, -1000};
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(p.pieces[i].s0, s0[i], 1e-12) << i;
    EXPECT_NEAR(p.pieces[i].v0, v0[i], 1e-12) << i;
    EXPECT_EQ(p.pieces[i].a0, a0[i]) << i;
  }
  const double total = 0.04 + 8.45 / 40 + 0.03 + 0.05 + 0.03 + 8.45 / 40 + 0.04;
  EXPECT_NEAR(p.end_time, total, 1e-12);
  EXPECT_EQ(p.ticks, static_cast<std::int64_t>(std::ceil(total / 1e-3 - 1e-9)));
  EXPECT_NEAR(p.length, 20.5, 1e-12);
}

TEST(FeedPlanner, ShortStretchPeaksBelowItsCap) {
  // Two ramps at 1000 mm/s^2 meet in the middle of 0.5 mm: v^2 = a L = 500.
  const PlannedProfile p = plan_profile({{0.5, 40, 1000}}, 1e-3);
  ASSERT_EQ(p.pieces.size(), 2u);
  EXPECT_NEAR(p.pieces[1].v0, std::sqrt(500.0), 1e-12);
  EXPECT_NEAR(p.pieces[1].s0, 0.25, 1e-12);
  EXPECT_NEAR(p.end_time, 2 * std::sqrt(500.0) / 1000, 1e-12);
}

TEST(FeedPlanner, BadStretchesAreConfigErrors) {
  EXPECT_THROW(plan_profile({{1, 0, 1000}}, 1e-3), Error);
  EXPECT_THROW(plan_profile({{1, 10, -1}}, 1e-3), Error);
  EXPECT_THROW(plan_profile({{std::nan(""), 10, 100}}, 1e-3), Error);
  EXPECT_THROW(plan_profile({{0, 10, 100}}, 1e-3), Error);  // no length at all
  EXPECT_THROW(plan_profile({{1, 10, 100}}, 0), Error);
}

TEST(PiecewiseProfile, Fenceposts) {
  const PlannedProfile p = plan_profile({{10, 40, 1000}, {0.5, 10, 1000}, {10, 40, 1000}}, 1e-3);
  const PiecewiseProfile<double> view = p.view();
  std::size_t cursor = 0;
  const auto start = view.at_tick(0, cursor);
  EXPECT_EQ(start.s, 0.0);
  EXPECT_EQ(start.v, 0.0);
  const auto end = view.at_tick(view.ticks(), cursor);
  EXPECT_EQ(end.s, p.length);
  EXPECT_EQ(end.v, 0.0);
  EXPECT_EQ(end.a, 0.0);
  EXPECT_EQ(view.at_tick(view.ticks() + 5, cursor).s, p.length);
  // Each piece ends where the next begins (speed and place), evaluated from its own start.
  for (std::size_t i = 0; i + 1 < p.pieces.size(); ++i) {
    const ProfilePiece<double>& a = p.pieces[i];
    const double tau = p.pieces[i + 1].t0 - a.t0;
    EXPECT_NEAR(a.v0 + a.a0 * tau, p.pieces[i + 1].v0, 1e-9) << i;
    EXPECT_NEAR(a.s0 + a.v0 * tau + a.a0 * tau * tau / 2, p.pieces[i + 1].s0, 1e-9) << i;
  }
  EXPECT_EQ(profile_check(view), TickStatus::working);
  EXPECT_EQ(profile_check(PiecewiseProfile<double>()), TickStatus::profile_empty);
}

// A tick that crosses far more pieces than the cursor's linear scan: the binary search must
// give the same state as a plain search from the start.
TEST(PiecewiseProfile, TickCrossingManyPiecesMatchesAPlainSearch) {
  std::vector<SpeedStretch> st;
  for (int i = 0; i < 2000; ++i) st.push_back({1e-3, i % 2 ? 30.0 : 29.0, 1e5});
  const PlannedProfile p = plan_profile(st, 1e-3);
  ASSERT_GT(p.pieces.size(), 1000u);
  const PiecewiseProfile<double> view = p.view();
  std::size_t cursor = 0;
  for (std::int64_t k = 0; k < view.ticks(); ++k) {
    const auto got = view.at_tick(k, cursor);
    const double t = static_cast<double>(k) * 1e-3;
    std::size_t i = 0;
    while (i + 1 < p.pieces.size() && p.pieces[i + 1].t0 <= t) ++i;
    const ProfilePiece<double>& q = p.pieces[i];
    const double tau = t - q.t0;
    if (k == 0) continue;
    EXPECT_EQ(cursor, i) << k;
    EXPECT_DOUBLE_EQ(got.v, q.v0 + q.a0 * tau) << k;
    EXPECT_DOUBLE_EQ(got.s, std::min(q.s0 + q.v0 * tau + q.a0 * tau * tau / 2, p.length)) << k;
  }
}

TEST(FeedPlanner, RandomStretchesKeepCapsAndAccelerationAtEveryTick) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> length(0.0, 8.0), cap(1.0, 120.0), acc(100.0, 3000.0);
  for (int c = 0; c < sweep_count(200); ++c) {
    std::vector<SpeedStretch> st(1 + rng() % 12);
    for (SpeedStretch& x : st)
      x = {rng() % 5 == 0 ? length(rng) / 50 : length(rng), cap(rng), acc(rng)};
    st.front().length += 0.1;
    const double ts = 1e-3;
    const PlannedProfile p = plan_profile(st, ts);
    std::vector<double> begin{0};
    for (const SpeedStretch& x : st) begin.push_back(begin.back() + x.length);
    const auto ticks = ticks_of(p);
    const auto cap_at = [&](double s) {  // the lower cap where two stretches meet
      double c = 1e300;
      for (std::size_t i = 0; i < st.size(); ++i)
        if (s >= begin[i] - 1e-9 && s <= begin[i + 1] + 1e-9) c = std::min(c, st[i].cap);
      return c;
    };
    double a_max = 0;
    for (const SpeedStretch& x : st) a_max = std::max(a_max, x.acceleration);
    ASSERT_EQ(ticks.back().s, p.length);
    ASSERT_NEAR(p.length, begin.back(), 1e-9);
    for (std::size_t k = 1; k < ticks.size(); ++k) {
      ASSERT_GE(ticks[k].s, ticks[k - 1].s) << c;
      ASSERT_LE(ticks[k].v, cap_at(ticks[k].s) * (1 + 1e-9)) << c << " tick " << k;
      // The distance per tick is the mean speed over it: its change is bounded by a Ts.
      if (k >= 2) {
        const double v1 = (ticks[k - 1].s - ticks[k - 2].s) / ts;
        const double v2 = (ticks[k].s - ticks[k - 1].s) / ts;
        ASSERT_LE(std::fabs(v2 - v1), a_max * ts * (1 + 1e-6) + 1e-9) << c << " tick " << k;
      }
    }
  }
}

// A path from points, one run.
Path path_of(const std::vector<Eigen::Vector3d>& points, double tolerance) {
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::tolerance, tolerance, 1.0};
  PathSet set = build_paths(points, settings);
  return std::move(set.runs.front());
}

// One stretch per segment at feed F and acceleration a.
void stretches_of(const Path& path, double feed, double a, std::vector<SpeedStretch>& st,
                  std::vector<double>& begin) {
  for (const Segment<double>& seg : path.segments()) {
    st.push_back({seg.length, feed, a});
    begin.push_back(seg.start);
  }
}

TEST(SpeedPlan, RightAngleCornerDipsToItsClosedFormSpeed) {
  // A parabola blend of tolerance d at a right angle has legs delta = 2 sqrt(2) d and peak
  // curvature 1 / (2 d) at its middle, so at acceleration limit A the constant speed through it
  // is sqrt(2 d A) (the planner keeps 1e-4 of every limit in reserve). F = 40, ramps at 500.
  const double d = 0.05, A = 1000, F = 40, a = 500;
  const Path path = path_of({{0, 0, 0}, {50, 0, 0}, {50, 50, 0}}, d);
  ASSERT_EQ(path.size(), 3u);
  MachineLimits limits;
  limits.max_acceleration = A;
  limits.max_speed = 300;
  std::vector<SpeedStretch> st;
  std::vector<double> begin;
  stretches_of(path, F, a, st, begin);
  const RunSpeedPlan plan = plan_run_speed(path, Cartesian{}, limits, st, begin, 1e-3);
  // The cap leaves cap_acceleration_room of the ramps' acceleration free:
  // |v^2 k + r t| = sqrt(v^4 / (4 d^2) + r^2) = A (1 - 1e-4).
  const double As = A * (1 - speed_plan_margin), r = cap_acceleration_room * a;
  const double vc = std::sqrt(2 * d * std::sqrt(As * As - r * r));
  const double delta = 2 * std::sqrt(2.0) * d;
  EXPECT_NEAR(plan.stretches[1].cap, vc, 1e-9 * vc);
  EXPECT_TRUE(plan.bindings[1].bound);
  EXPECT_EQ(plan.bindings[1].limit, LimitKind::tool_acceleration);
  EXPECT_EQ(plan.rounds, 1);
  // Pieces: up to F, cruise, down to vc ending where the blend starts, vc through the blend,
  // up to F, cruise, down to rest. Transition lengths are (F^2 - vc^2) / (2 a).
  const auto& p = plan.profile.pieces;
  ASSERT_EQ(p.size(), 7u);
  const double ramp = (F * F - vc * vc) / (2 * a);
  EXPECT_NEAR(p[2].s0, 50 - delta - ramp, 1e-9);
  EXPECT_EQ(p[2].a0, -a);
  EXPECT_NEAR(p[3].s0, 50 - delta, 1e-9);
  EXPECT_NEAR(p[3].v0, vc, 1e-9);
  EXPECT_EQ(p[3].a0, 0.0);
  EXPECT_NEAR(p[4].s0, 50 - delta + path.segment(1).length, 1e-9);
  EXPECT_NEAR(p[5].s0 - p[4].s0, ramp, 1e-9);
  // The stepper through the blend: the speed is vc on every tick, the step v Ts to 1e-9.
  Stepper stepper(path, plan.profile.view(), StepperMode::exact);
  Setpoint sp, prev;
  std::size_t blend_ticks = 0;
  bool first = true;
  while (stepper.step(sp) == TickStatus::working) {
    if (!first && sp.segment == 1 && prev.segment == 1) {
      ++blend_ticks;
      EXPECT_NEAR(sp.speed, vc, 1e-9 * vc);
      EXPECT_NEAR(sp.s - prev.s, vc * 1e-3, 1e-9 * vc * 1e-3);
    }
    prev = sp;
    first = false;
  }
  EXPECT_GT(blend_ticks, 10u);
  // Taylor mode follows the same time law: the same speeds, positions close to the exact ones.
  Stepper exact(path, plan.profile.view(), StepperMode::exact);
  Stepper taylor(path, plan.profile.view(), StepperMode::taylor);
  Setpoint e, t;
  double worst = 0;
  for (;;) {
    const TickStatus se = exact.step(e), st2 = taylor.step(t);
    ASSERT_EQ(se, st2);
    ASSERT_EQ(e.speed, t.speed);
    worst = std::max(worst, (e.position - t.position).norm());
    if (se == TickStatus::finished) break;
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(t.position, path.end_point());
}

// Largest finite-difference joint speed and acceleration of the stepped run, over its limits.
template <typename K>
double measured_ratio(const Path& path, const K& kin, const PlannedProfile& profile,
                      const MachineLimits& lim, double ts, double& speed_ratio) {
  Stepper stepper(path, profile.view(), StepperMode::exact);
  std::vector<Eigen::Vector3d> q;
  Setpoint sp;
  JointState js;
  for (;;) {
    const TickStatus status = stepper.step(sp);
    EXPECT_EQ(kin.joint_state(sp.position, sp.velocity, sp.acceleration, js), KinematicsStatus::ok);
    q.push_back(js.position);
    speed_ratio = std::max(speed_ratio, sp.speed / lim.max_speed);
    if (status == TickStatus::finished) break;
  }
  double worst = 0;
  for (std::size_t k = 1; k + 1 < q.size(); ++k) {
    const Eigen::Vector3d qd = (q[k + 1] - q[k - 1]) / (2 * ts);
    const Eigen::Vector3d qdd = (q[k + 1] - 2 * q[k] + q[k - 1]) / (ts * ts);
    if (detail::axis_joints<K>::value) {
      worst = std::max({worst, qd.norm() / lim.max_speed, qdd.norm() / lim.max_acceleration});
    } else {
      worst = std::max({worst, qd.cwiseAbs().maxCoeff() / lim.max_joint_velocity,
                        qdd.cwiseAbs().maxCoeff() / lim.max_joint_acceleration});
    }
  }
  return worst;
}

// Random polylines, limits and feeds on both machines: at every tick every limit holds as
// measured by finite differences of the joint positions (up to their discretisation: a
// central difference over 2 Ts averages the acceleration, so it never exceeds the largest),
// no speed exceeds its feed, and ramps occur only where a cap needs them. With a jerk limit
// (> 0 [mm/s^3]) the tangential acceleration, by finite differences of the stepped speed, also
// stays within the stretches' and changes by at most jerk * Ts between ticks.
template <typename K>
void random_runs(const K& kin, bool delta, unsigned seed, double jerk = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), feed(5.0, 150.0), acc(200.0, 3000.0);
  for (int c = 0; c < sweep_count(12); ++c) {
    std::vector<Eigen::Vector3d> pts{{0.0, 0.0, delta ? 50.0 : 0.0}};
    const int n = 3 + static_cast<int>(rng() % 20);
    for (int i = 0; i < n; ++i) {
      const double step = rng() % 3 == 0 ? 0.3 : 8.0;
      Eigen::Vector3d next =
          pts.back() + step * Eigen::Vector3d(unit(rng), unit(rng), 0.1 * unit(rng));
      next.x() = std::clamp(next.x(), -60.0, 60.0);
      next.y() = std::clamp(next.y(), -60.0, 60.0);
      pts.push_back(next);
    }
    const Path path = path_of(pts, 0.02 + 0.1 * std::fabs(unit(rng)));
    MachineLimits lim;
    if (delta) {
      lim.max_joint_velocity = 150 + 200 * std::fabs(unit(rng));
      lim.max_joint_acceleration = 500 + 3000 * std::fabs(unit(rng));
    } else {
      lim.max_speed = 100 + 200 * std::fabs(unit(rng));
      lim.max_acceleration = 500 + 3000 * std::fabs(unit(rng));
    }
    std::vector<SpeedStretch> st;
    std::vector<double> begin;
    for (const Segment<double>& seg : path.segments()) {
      st.push_back({seg.length, feed(rng), acc(rng), jerk});
      begin.push_back(seg.start);
    }
    double a_max = 0;
    for (const SpeedStretch& x : st) a_max = std::max(a_max, x.acceleration);
    const RunSpeedPlan plan = plan_run_speed(path, kin, lim, st, begin, 1e-3);
    double speed_ratio = 0;
    const double ratio = measured_ratio(path, kin, plan.profile, lim, 1e-3, speed_ratio);
    EXPECT_LE(ratio, 1 + 1e-6) << "case " << c;
    EXPECT_LE(speed_ratio, 1 + 1e-9) << "case " << c;
    // Never above the requested feed, and on a cruise piece the step is constant.
    Stepper stepper(path, plan.profile.view(), StepperMode::exact);
    Setpoint sp, prev;
    bool started = false;
    std::size_t stretch = 0;
    double a_prev = 0;
    while (stepper.step(sp) == TickStatus::working) {
      stretch = detail::stretch_at(plan.begin, sp.s, stretch);
      if (jerk > 0 && started) {
        const double a = (sp.speed - prev.speed) / 1e-3;
        EXPECT_LE(std::fabs(a), a_max * (1 + 1e-9) + 1e-6) << "case " << c;
        EXPECT_LE(std::fabs(a - a_prev), jerk * 1e-3 * (1 + 1e-9) + 1e-6) << "case " << c;
        a_prev = a;
      }
      EXPECT_LE(sp.speed, plan.requested[stretch] * (1 + 1e-9));
      if (started && sp.tangential_acceleration == 0 && prev.tangential_acceleration == 0 &&
          sp.speed == prev.speed && sp.speed > 0) {
        EXPECT_NEAR((sp.s - prev.s) / (sp.speed * 1e-3), 1.0, 1e-9);
      }
      prev = sp;
      started = true;
    }
  }
}

// A vase-mode spiral (radius 30 mm, 200 vertices a turn) at 280 mm/s on a Cartesian machine of
// 2000 mm/s^2: every blend is held at about sqrt(2000 * 30) by the tool acceleration, so no
// blend has tangential acceleration to spare. Planned before with a cap per blend (they differ
// in the fifth digit) and no room left: each round's repair moved a 2 % dip one blend further,
// and after 200 rounds the run was refused. Now the blends share one cap with room for the
// ramps: a few rounds, the limits hold by finite differences, and the blends between the ramps
// run at one speed.
TEST(SpeedPlan, SpiralOfBlendsAtTheirLimitPlansInFewRounds) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    const double t = 2 * M_PI * i / 200;
    pts.emplace_back(30 * std::cos(t), 30 * std::sin(t), 0.2 + 0.02 * i / 200);
  }
  const Path path = path_of(pts, 0.05);
  MachineLimits lim;
  lim.max_acceleration = 2000;
  lim.max_speed = 300;
  std::vector<SpeedStretch> st;
  std::vector<double> begin;
  stretches_of(path, 280, 1000, st, begin);
  const RunSpeedPlan plan = plan_run_speed(path, Cartesian{}, lim, st, begin, 1e-3);
  EXPECT_LE(plan.rounds, 5);
  double speed_ratio = 0;
  EXPECT_LE(measured_ratio(path, Cartesian{}, plan.profile, lim, 1e-3, speed_ratio), 1 + 1e-6);
  // Beyond the ramps (100 mm: v^2 / 2a is 30 mm), every blend tick at the lowest blend cap.
  double lowest = 280;
  for (std::size_t j = 0; j < plan.stretches.size(); ++j)
    if (path.segment(j).kind != SegmentKind::line) lowest = std::min(lowest, plan.stretches[j].cap);
  EXPECT_LT(lowest, std::sqrt(2000.0 * 30));
  Stepper stepper(path, plan.profile.view(), StepperMode::exact);
  Setpoint sp;
  std::size_t cruise = 0;
  while (stepper.step(sp) == TickStatus::working) {
    if (sp.s < 100 || sp.s > path.length() - 100) continue;
    if (path.segment(sp.segment).kind == SegmentKind::line) continue;
    ++cruise;
    ASSERT_NEAR(sp.speed, lowest, 1e-9 * lowest) << "at s = " << sp.s;
  }
  EXPECT_GT(cruise, 5000u);
}

TEST(SpeedPlan, RandomRunsKeepCartesianLimitsByFiniteDifferences) {
  random_runs(Cartesian{}, false, 3);
}

TEST(SpeedPlan, RandomRunsKeepDeltaLimitsByFiniteDifferences) {
  random_runs(LinearDelta{}, true, 4);
}

TEST(SpeedPlan, RandomJerkLimitedRunsKeepCartesianLimitsByFiniteDifferences) {
  random_runs(Cartesian{}, false, 5, 30000);
}

TEST(SpeedPlan, RandomJerkLimitedRunsKeepDeltaLimitsByFiniteDifferences) {
  random_runs(LinearDelta{}, true, 6, 30000);
}

}  // namespace
