// The per-tick path allocates nothing: a counting global operator new (counting_allocator.cpp)
// and Eigen's own run-time malloc guard watch whole stepped runs after construction.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include "counting_allocator.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/feed_planner.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;

TEST(RealTime, CounterSeesAllocations) {
  const long before = fx::allocation_count();
  void* volatile raw = ::operator new(16);  // volatile: the pair must not be optimised away
  ::operator delete(raw);
  EXPECT_EQ(fx::allocation_count() - before, 1);
}

void expect_run_allocates_nothing(const Path& path, StepperMode mode) {
  const MotionSettings m{20.0, 500.0, 1e-3};
  Stepper stepper(path, m, mode);  // construction may allocate
  const LinearDelta delta;
  Setpoint sp;
  JointState joints;
  std::int64_t ticks = 0;
  const long before = fx::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  while (!stepper.done()) {
    ASSERT_FALSE(is_error(stepper.step(sp)));
    Eigen::Vector3d p = sp.position;
    p.z() += 50;  // into the default delta's workspace
    delta.joint_state(p, sp.velocity, sp.acceleration, joints);
    ++ticks;
  }
  stepper.reset();
  ASSERT_FALSE(is_error(stepper.step(sp)));
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(fx::allocation_count() - before, 0);
  EXPECT_GT(ticks, 1000);
}

TEST(RealTime, ExactRunAllocatesNothing) {
  expect_run_allocates_nothing(fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45),
                               StepperMode::exact);
  expect_run_allocates_nothing(fx::parabola_path(fx::spiral(2000, 0.1), 0.45), StepperMode::exact);
}

TEST(RealTime, TaylorRunAllocatesNothing) {
  expect_run_allocates_nothing(fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45),
                               StepperMode::taylor);
}

TEST(RealTime, RationalBlendsAllocateNothing) {
  PathSettings settings;
  settings.blend = {BlendShape::rational, BlendSizing::tolerance, 0.02, 3.0};
  const PathSet set = build_paths(fx::polygon_circle(36, 20.0), settings);
  expect_run_allocates_nothing(set.runs.at(0), StepperMode::exact);
  expect_run_allocates_nothing(set.runs.at(0), StepperMode::taylor);
}

TEST(RealTime, G2BlendsAllocateNothing) {
  PathSettings settings;
  settings.blend = {BlendShape::g2, BlendSizing::tolerance, 0.02, 1.0};
  for (const auto& pts : {fx::polygon_circle(36, 20.0), fx::zigzag(12, 90.0, 5.0)}) {
    const PathSet set = build_paths(pts, settings);
    expect_run_allocates_nothing(set.runs.at(0), StepperMode::exact);
    expect_run_allocates_nothing(set.runs.at(0), StepperMode::taylor);
  }
}

// Steps `planned` on `path` in both modes, checking that no tick allocates.
void expect_profile_allocates_nothing(const Path& path, const PlannedProfile& planned) {
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Stepper stepper(path, planned.view(), mode);
    Setpoint sp;
    std::int64_t ticks = 0;
    const long before = fx::allocation_count();
    Eigen::internal::set_is_malloc_allowed(false);
    while (stepper.step(sp) == TickStatus::working) ++ticks;
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(fx::allocation_count() - before, 0);
    EXPECT_GT(ticks, 1000);
  }
}

// A planned profile with a slow stretch in the middle: the piece cursor, not only the segment
// cursor, runs without allocating.
TEST(RealTime, PlannedProfileAllocatesNothing) {
  const Path path = fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45);
  const double L = path.length();
  expect_profile_allocates_nothing(
      path, plan_profile({{L / 3, 20, 500}, {L / 3, 5, 500}, {L - 2 * (L / 3), 20, 500}}, 1e-3));
}

// The same with S-curves (pieces with jerk, SpeedStretch::jerk > 0).
TEST(RealTime, JerkLimitedProfileAllocatesNothing) {
  const Path path = fx::parabola_path(fx::polygon_circle(72, 20.0), 0.45);
  const double L = path.length();
  const PlannedProfile planned = plan_profile(
      {{L / 3, 20, 500, 20000}, {L / 3, 5, 500, 20000}, {L - 2 * (L / 3), 20, 500, 20000}}, 1e-3);
  bool jerk = false;
  for (const auto& p : planned.pieces) jerk = jerk || p.j != 0;
  ASSERT_TRUE(jerk);
  expect_profile_allocates_nothing(path, planned);
}

}  // namespace
