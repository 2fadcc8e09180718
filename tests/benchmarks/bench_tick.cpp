// Per-tick cost of our stepper (exact and Taylor modes) and of the exact stepper followed by the
// linear delta's joint state, on the three shared cases (issue 8). One benchmark iteration is one
// servo tick. When a run finishes the stepper is reset inside the timed loop: reset() is four
// stores once per run of 4 000 to 10 000 ticks, so it adds well under 0.01 ns per tick, far
// less than PauseTiming()/ResumeTiming() would.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "stepper_fixtures.hpp"

namespace {

using steadyfeed::LinearDelta;
using steadyfeed::MotionSettings;
using steadyfeed::Path;
using steadyfeed::Setpoint;
using steadyfeed::Stepper;
using steadyfeed::StepperMode;
using steadyfeed::TickStatus;

// Servo period 1 ms, speed 20 mm/s, acceleration 500 mm/s^2, as for KDL in bench_kdl.cpp.
const MotionSettings motion{20.0, 500.0, 1e-3};
// Lift into the default delta's workspace [mm].
const Eigen::Vector3d lift(0, 0, 50);

// The paths of the three cases, built once: parabola blends with the case's delta (the spiral's
// 0.45 mm is capped to half-edges by the builder).
const Path& case_path(int which) {
  static const Path four = steadyfeed::test::parabola_path(steadyfeed::test::four_points(), 1.0);
  static const Path circle =
      steadyfeed::test::parabola_path(steadyfeed::test::polygon_circle(72, 20), 0.45);
  static const Path spiral =
      steadyfeed::test::parabola_path(steadyfeed::test::spiral(2000, 0.1), 0.45);
  return which == 0 ? four : which == 1 ? circle : spiral;
}

// The same cases with G2 blends at the parabola's tolerance (issue 20): its deviation
// delta sin(theta/2) / 2 on the four-point and 72-gon corners; the spiral's delta, capped
// like the parabola's, gives no single tolerance, so it keeps delta 0.45 mm.
const Path& g2_case_path(int which) {
  const auto build = [](const std::vector<Eigen::Vector3d>& pts, steadyfeed::BlendSizing sizing,
                        double size) {
    steadyfeed::PathSettings settings;
    settings.blend = {steadyfeed::BlendShape::g2, sizing, size, 1.0};
    return steadyfeed::build_paths(pts, settings).runs.at(0);
  };
  using steadyfeed::BlendSizing;
  static const Path four =
      build(steadyfeed::test::four_points(), BlendSizing::tolerance, 0.5 * std::sin(M_PI / 4));
  static const Path circle = build(steadyfeed::test::polygon_circle(72, 20), BlendSizing::tolerance,
                                   0.225 * std::sin(M_PI / 72));
  static const Path spiral = build(steadyfeed::test::spiral(2000, 0.1), BlendSizing::delta, 0.45);
  return which == 0 ? four : which == 1 ? circle : spiral;
}

void BM_tick_path(benchmark::State& state, const Path& path, StepperMode mode) {
  Stepper stepper(path, motion, mode);
  Setpoint sp;
  for (auto _ : state) {
    if (stepper.step(sp) == TickStatus::finished) stepper.reset();
    benchmark::DoNotOptimize(sp);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["ticks_per_run"] = static_cast<double>(stepper.setpoint_count());
}

void BM_tick(benchmark::State& state, int which, StepperMode mode) {
  BM_tick_path(state, case_path(which), mode);
}

void BM_tick_g2(benchmark::State& state, int which, StepperMode mode) {
  BM_tick_path(state, g2_case_path(which), mode);
}

void BM_tick_delta(benchmark::State& state, int which) {
  const Path& path = case_path(which);
  const LinearDelta delta = steadyfeed::make_linear_delta({});
  Stepper stepper(path, motion, StepperMode::exact);
  Setpoint sp;
  steadyfeed::JointState js;
  int bad = 0;
  for (auto _ : state) {
    if (stepper.step(sp) == TickStatus::finished) stepper.reset();
    bad += delta.joint_state(sp.position + lift, sp.velocity, sp.acceleration, js) !=
           steadyfeed::KinematicsStatus::ok;
    benchmark::DoNotOptimize(js);
  }
  if (bad != 0) state.SkipWithError("path left the delta's workspace");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

const char* const case_names[3] = {"four", "circle", "spiral"};

// Registered in order exact, taylor, delta per case so that tables read the same way.
const bool registered = [] {
  for (int c = 0; c < 3; ++c) {
    const std::string name = case_names[c];
    benchmark::RegisterBenchmark(("BM_tick/exact/" + name).c_str(), BM_tick, c, StepperMode::exact);
    benchmark::RegisterBenchmark(("BM_tick/taylor/" + name).c_str(), BM_tick, c,
                                 StepperMode::taylor);
    benchmark::RegisterBenchmark(("BM_tick/delta/" + name).c_str(), BM_tick_delta, c);
  }
  // G2 blends after all parabola cases, so that existing tables keep their rows.
  for (int c = 0; c < 3; ++c) {
    const std::string name = case_names[c];
    benchmark::RegisterBenchmark(("BM_tick/exact/g2-" + name).c_str(), BM_tick_g2, c,
                                 StepperMode::exact);
    benchmark::RegisterBenchmark(("BM_tick/taylor/g2-" + name).c_str(), BM_tick_g2, c,
                                 StepperMode::taylor);
  }
  return true;
}();

}  // namespace
