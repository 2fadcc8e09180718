// Jerk-limited speed changes (s_curve.hpp, SpeedStretch::jerk, planner.max_jerk): closed forms
// of time and distance, the reachable speed, and stepped runs whose acceleration is measured by
// finite differences of the stepped positions, not by the planner's own numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/feed_planner.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/plan/run_speed_plan.hpp"
#include "steadyfeed/plan/s_curve.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;

TEST(SCurve, DurationAndDistanceInClosedForm) {
  const double A = 1000, J = 50000;  // the acceleration reaches A from dv = A^2 / J = 20 mm/s on
  EXPECT_DOUBLE_EQ(s_curve_duration(40, A, J), 40 / A + A / J);
  EXPECT_DOUBLE_EQ(s_curve_duration(-40, A, J), 40 / A + A / J);
  EXPECT_DOUBLE_EQ(s_curve_duration(5, A, J), 2 * std::sqrt(5 / J));
  EXPECT_DOUBLE_EQ(s_curve_duration(20, A, J), 2 * A / J);  // both forms agree at the knee
  EXPECT_DOUBLE_EQ(s_curve_distance(0, 40, A, J), 20 * (40 / A + A / J));
  EXPECT_DOUBLE_EQ(s_curve_distance(15, 10, A, J), 12.5 * 2 * std::sqrt(5 / J));
}

// The pieces of one change, integrated by the piece formulas: they end at v1, at zero
// acceleration, after the closed-form time and distance, with |a| at most A.
TEST(SCurve, PiecesEndAtTheTargetSpeedWithZeroAcceleration) {
  const double A = 1000, J = 50000;
  for (const auto& [v0, v1] : std::vector<std::pair<double, double>>{
           {0, 40}, {40, 0}, {10, 15}, {15, 10}, {3, 23}, {60, 12.5}}) {
    std::vector<ProfilePiece<double>> pieces;
    double t = 0, s = 0;
    append_s_curve(v0, v1, A, J, t, s, pieces);
    const double dv = std::fabs(v1 - v0);
    ASSERT_EQ(pieces.size(), dv > A * A / J ? 3u : 2u) << v0 << " " << v1;
    EXPECT_NEAR(t, s_curve_duration(dv, A, J), 1e-15);
    EXPECT_NEAR(s, s_curve_distance(v0, v1, A, J), 1e-14);
    const ProfilePiece<double>& last = pieces.back();
    const double tau = t - last.t0;
    EXPECT_NEAR(last.v0 + tau * (last.a0 + tau * last.j / 2), v1, 1e-12);
    EXPECT_NEAR(last.a0 + tau * last.j, 0.0, 1e-9);
    EXPECT_EQ(pieces.front().a0, 0.0);
    const double peak = std::min(A, std::sqrt(J * dv));
    for (const auto& p : pieces) EXPECT_LE(std::fabs(p.a0), peak * (1 + 1e-15));
  }
}

TEST(SCurve, ReachInvertsTheDistanceAndNeverBeatsTheTrapezoid) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> speed(0, 200), len(-4, 2), acc(100, 5000), jerk(3, 7);
  for (int c = 0; c < 2000; ++c) {
    const double v0 = c % 5 == 0 ? 0.0 : speed(rng), L = std::pow(10.0, len(rng));
    const double A = acc(rng), J = std::pow(10.0, jerk(rng));
    const double v = s_curve_reach(v0, L, A, J);
    ASSERT_GE(v, v0);
    // v - v0 carries the rounding of v (eps v): the distance is as exact as that allows.
    const double tol = 1e-12 * std::max(L, 1.0) + 1e-15 * L * v / std::max(v - v0, 1e-300);
    EXPECT_NEAR(s_curve_distance(v0, v, A, J), L, tol) << c;
    EXPECT_NEAR(s_curve_distance(v, v0, A, J), L, tol) << c;
    EXPECT_LE(v * v, v0 * v0 + 2 * A * L * (1 + 1e-12)) << c;
  }
  EXPECT_EQ(s_curve_reach(7, 0, 1000, 1e4), 7.0);
}

TEST(SCurve, LongLineTakesLOverFPlusFOverAPlusAOverJ) {
  // F = 40 >= A^2 / J = 20: each change takes F/A + A/J, the cruise (L - F (F/A + A/J)) / F.
  const double L = 100, F = 40, A = 1000, J = 50000, ts = 1e-3;
  const PlannedProfile p = plan_profile({{L, F, A, J}}, ts);
  ASSERT_EQ(p.pieces.size(), 7u);
  const double T = L / F + F / A + A / J;
  EXPECT_NEAR(p.end_time, T, 1e-12);
  EXPECT_NEAR(p.length, L, 1e-12);
  EXPECT_GE(static_cast<double>(p.ticks) * ts, p.end_time);
  EXPECT_LT(static_cast<double>(p.ticks - 1) * ts, p.end_time);
  EXPECT_EQ(p.pieces[3].j, 0.0);
  EXPECT_EQ(p.pieces[3].a0, 0.0);
  EXPECT_NEAR(p.pieces[3].v0, F, 1e-12);
  EXPECT_NEAR(p.pieces[3].s0, F / 2 * (F / A + A / J), 1e-12);
  // The same run without a jerk limit: A/J shorter.
  EXPECT_NEAR(plan_profile({{L, F, A}}, ts).end_time, T - A / J, 1e-12);
}

TEST(SCurve, SmallChangeIsATriangleInAcceleration) {
  // F = 10 < A^2 / J = 20: the acceleration peaks at sqrt(J F) < A, each change takes
  // 2 sqrt(F / J).
  const double L = 30, F = 10, A = 1000, J = 50000;
  const PlannedProfile p = plan_profile({{L, F, A, J}}, 1e-3);
  ASSERT_EQ(p.pieces.size(), 5u);
  EXPECT_NEAR(p.end_time, L / F + 2 * std::sqrt(F / J), 1e-12);
  EXPECT_NEAR(p.pieces[1].a0, std::sqrt(J * F), 1e-9);
  EXPECT_NEAR(p.pieces[4].a0, -std::sqrt(J * F), 1e-9);
}

TEST(SCurve, ShortStretchPeaksBelowItsCap) {
  // 0.5 mm at cap 40: the two triangles meet at p with 2 D(0, p) = 0.5, p^1.5 / sqrt(J) = 0.25.
  const double J = 50000;
  const PlannedProfile p = plan_profile({{0.5, 40, 1000, J}}, 1e-3);
  const double peak = std::pow(0.25 * std::sqrt(J), 2.0 / 3.0);
  ASSERT_EQ(p.pieces.size(), 4u);
  EXPECT_NEAR(p.pieces[2].v0, peak, 1e-9);  // each jerk phase changes the speed by peak / 2
  EXPECT_NEAR(p.pieces[1].v0, peak / 2, 1e-9);
  EXPECT_NEAR(p.end_time, 4 * std::sqrt(peak / J), 1e-12);
  EXPECT_NEAR(p.length, 0.5, 1e-15);
}

TEST(SCurve, BadJerkIsAConfigError) {
  EXPECT_THROW(plan_profile({{1, 10, 100, -1}}, 1e-3), Error);
  EXPECT_THROW(plan_profile({{1, 10, 100, std::nan("")}}, 1e-3), Error);
  EXPECT_THROW(plan_profile({{1, 10, 100, INFINITY}}, 1e-3), Error);
}

// Random stretches, as in test_speed_plan.
std::vector<SpeedStretch> random_stretches(std::mt19937& rng, double jerk) {
  std::uniform_real_distribution<double> length(0.0, 8.0), cap(1.0, 120.0), acc(100.0, 3000.0);
  std::vector<SpeedStretch> st(1 + rng() % 12);
  for (SpeedStretch& x : st)
    x = {rng() % 5 == 0 ? length(rng) / 50 : length(rng), cap(rng), acc(rng), jerk};
  st.front().length += 0.1;
  return st;
}

TEST(SCurve, NeverShorterThanTheTrapezoidAndConvergesToItAsJerkGrows) {
  std::mt19937 rng(7);
  double worst_gap = 0;
  for (int c = 0; c < 300; ++c) {
    std::vector<SpeedStretch> st = random_stretches(rng, 0.0);
    const double trapezoid = plan_profile(st, 1e-3).end_time;
    double previous = INFINITY;
    for (double J : {1e3, 1e4, 1e5, 1e6, 1e9}) {
      for (SpeedStretch& x : st) x.jerk = J;
      const double t = plan_profile(st, 1e-3).end_time;
      EXPECT_GE(t, trapezoid * (1 - 1e-12)) << c << " J " << J;
      EXPECT_LE(t, previous * (1 + 1e-12)) << c << " J " << J;  // a higher J is never slower
      previous = t;
    }
    worst_gap = std::max(worst_gap, (previous - trapezoid) / trapezoid);
  }
  EXPECT_LT(worst_gap, 1e-3);  // J = 1e9: A/J is a few microseconds per change
}

// A straight line: the stepped x is the arc length, so its differences measure the speed and
// the acceleration without any of the planner's numbers. Returns the largest change of the
// acceleration between ticks [mm/s^2]; checks |a| <= A and the speed against the caps.
double stepped_acceleration_jump(const std::vector<SpeedStretch>& st, double ts) {
  double length = 0, A = 0;
  for (const SpeedStretch& x : st) length += x.length, A = std::max(A, x.acceleration);
  const Path path = fx::parabola_path({{0, 0, 0}, {length, 0, 0}}, 0.1);
  const PlannedProfile p = plan_profile(st, ts);
  Stepper stepper(path, p.view(), StepperMode::exact);
  std::vector<double> x;
  Setpoint sp;
  while (stepper.step(sp) == TickStatus::working) x.push_back(sp.position.x());
  x.push_back(sp.position.x());
  const auto cap_at = [&](double s) {
    double begin = 0, c = 0;
    for (const SpeedStretch& y : st) {
      if (s >= begin - 1e-9 && s <= begin + y.length + 1e-9) c = std::max(c, y.cap);
      begin += y.length;
    }
    return c;
  };
  double jump = 0, previous = 0;
  const double noise = 1e-6;  // rounding of x (1e-14 mm) over Ts^2
  for (std::size_t k = 1; k + 1 < x.size(); ++k) {
    EXPECT_LE((x[k + 1] - x[k]) / ts, std::max(cap_at(x[k]), cap_at(x[k + 1])) * (1 + 1e-9));
    const double a = (x[k + 1] - 2 * x[k] + x[k - 1]) / (ts * ts);
    EXPECT_LE(std::fabs(a), A * (1 + 1e-9) + noise) << k;
    if (k > 1) jump = std::max(jump, std::fabs(a - previous));
    previous = a;
  }
  return jump;
}

TEST(SCurve, SteppedAccelerationChangesByAtMostJerkTimesPeriod) {
  // The second difference of x is a mean of the acceleration over two ticks, so between ticks
  // it changes by at most J Ts; the trapezoid's steps by A make the same measure fail.
  const double J = 50000, ts = 1e-3;
  const std::vector<SpeedStretch> jerk{
      {20, 40, 1000, J}, {5, 10, 1000, J}, {0.3, 30, 800, J}, {35, 60, 2000, J}};
  EXPECT_LE(stepped_acceleration_jump(jerk, ts), J * ts * (1 + 1e-9) + 1e-6);
  std::vector<SpeedStretch> plain = jerk;
  for (SpeedStretch& x : plain) x.jerk = 0;
  EXPECT_GT(stepped_acceleration_jump(plain, ts), 5 * J * ts);
  std::mt19937 rng(13);
  for (int c = 0; c < 40; ++c)
    EXPECT_LE(stepped_acceleration_jump(random_stretches(rng, J), ts), J * ts * (1 + 1e-9) + 1e-6)
        << c;
}

// State of the profile at time t [s] by the piece formulas in long double: an evaluation that
// shares nothing with the stepper's.
void reference_state(const PlannedProfile& p, long double t, long double& s, long double& v) {
  std::size_t i = 0;
  while (i + 1 < p.pieces.size() && p.pieces[i + 1].t0 <= t) ++i;
  const ProfilePiece<double>& q = p.pieces[i];
  const long double tau = std::min<long double>(t, p.end_time) - q.t0;
  s = q.s0 + tau * (q.v0 + tau * (q.a0 / 2.0L + tau * q.j / 6.0L));
  v = q.v0 + tau * (q.a0 + tau * q.j / 2.0L);
  if (t >= p.end_time) v = 0;
}

TEST(SCurve, StepperFollowsAJerkProfileThroughBlendsToOneIn1e9) {
  // A cornered path, the limits checked by plan_run_speed; the exact stepper's arc length and
  // speed match the piece formulas, and the distance it travels (measured by an independent
  // quadrature of the path) matches the profile's.
  const Path path = fx::parabola_path(fx::zigzag(12, 70, 6.0), 0.6);
  MachineLimits limits;
  limits.max_acceleration = 2000;
  limits.max_speed = 300;
  std::vector<SpeedStretch> st;
  std::vector<double> begin;
  for (const Segment<double>& seg : path.segments()) {
    st.push_back({seg.length, 60, 1500, 40000});
    begin.push_back(seg.start);
  }
  const RunSpeedPlan plan = plan_run_speed(path, Cartesian{}, limits, st, begin, 1e-3);
  bool jerk_pieces = false;
  for (const auto& q : plan.profile.pieces) jerk_pieces = jerk_pieces || q.j != 0;
  ASSERT_TRUE(jerk_pieces);
  Stepper stepper(path, plan.profile.view(), StepperMode::exact);
  Setpoint sp, prev;
  std::int64_t k = 0;
  while (stepper.step(sp) == TickStatus::working) {
    long double s, v;
    reference_state(plan.profile, static_cast<long double>(k) * 1e-3L, s, v);
    EXPECT_NEAR(sp.speed, static_cast<double>(v), 1e-9 * std::max(1.0, sp.speed)) << k;
    EXPECT_NEAR(sp.s, static_cast<double>(s), 1e-9 * std::max(1.0, sp.s)) << k;
    if (k > 0) {
      const long double moved = fx::travelled(path, prev, sp);
      EXPECT_NEAR(static_cast<double>(moved), sp.s - prev.s, 1e-9 * std::max(1.0, sp.s - prev.s))
          << k;
    }
    prev = sp;
    ++k;
  }
  EXPECT_EQ(sp.position, path.end_point());
  EXPECT_EQ(k, plan.profile.ticks);
}

}  // namespace
