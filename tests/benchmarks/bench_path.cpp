// Our side of issue 8's path measurements: path construction per vertex (build_paths) and the
// geometry of our blends at equal corner tolerance, reported as counters (bench_kdl.cpp has the
// KDL side of both).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "bench_cases.hpp"
#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "stepper_fixtures.hpp"

namespace {

using steadyfeed::BlendShape;
using steadyfeed::BlendSizing;
using steadyfeed::Path;
using steadyfeed::PathSettings;

// Path speed of the geometry comparison [mm/s].
constexpr double geometry_speed = 20.0;
// Samples per blend and per line when scanning a path [-].
constexpr int blend_samples = 2000;
constexpr int line_samples = 200;

using steadyfeed::bench::case_delta;
using steadyfeed::bench::case_names;
using steadyfeed::bench::case_points;

void BM_build_ours(benchmark::State& state, int which) {
  const std::vector<Eigen::Vector3d> pts = case_points(which);
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, case_delta[which], 1.0};
  std::size_t segments = 0;
  for (auto _ : state) {
    steadyfeed::PathSet set = steadyfeed::build_paths(pts, settings);
    segments = set.runs.front().size();
    benchmark::DoNotOptimize(set);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(pts.size()));
  state.counters["vertices"] = static_cast<double>(pts.size());
  state.counters["segments"] = static_cast<double>(segments);
}

// Corner tolerance of the geometry comparison [mm]: four-point case, 72-gon (bench_kdl.cpp
// sizes KDL's one radius from the same numbers).
constexpr double geometry_tolerance[2] = {0.25, 0.01};

// Peak curvature and peak joint acceleration of our path at constant speed, shape `shape`.
void BM_geometry_ours(benchmark::State& state, int which, BlendShape shape) {
  const std::vector<Eigen::Vector3d> pts = case_points(which);
  PathSettings settings;
  settings.blend = {shape, BlendSizing::tolerance, geometry_tolerance[which], 2.0};
  const steadyfeed::PathSet set = steadyfeed::build_paths(pts, settings);
  const Path& path = set.runs.front();
  const steadyfeed::LinearDelta delta = steadyfeed::make_linear_delta({});
  const Eigen::Vector3d lift(0, 0, 50);
  double reported = 0, sampled = 0, joint = 0, blend_delta = 0;
  bool capped = false;
  for (auto _ : state) {
    for (const steadyfeed::CornerReport& c : path.corners()) {
      reported = std::max(reported, c.peak_curvature);
      blend_delta = std::max(blend_delta, c.delta);
      capped = capped || c.capped;
    }
    for (const steadyfeed::Segment<double>& seg : path.segments()) {
      const int n = seg.kind == steadyfeed::SegmentKind::line ? line_samples : blend_samples;
      for (int k = 0; k <= n; ++k) {
        const auto j = seg.jet(static_cast<double>(k) / n);
        const double speed = j.first.norm();
        if (!(speed > 0)) continue;
        const Eigen::Vector3d t = j.first / speed;
        const Eigen::Vector3d kv = (j.second - j.second.dot(t) * t) / (speed * speed);
        Eigen::Vector3d jt, g;
        delta.tangent_terms(j.point + lift, t, kv, jt, g);
        sampled = std::max(sampled, kv.norm());
        joint = std::max(joint, geometry_speed * geometry_speed * g.cwiseAbs().maxCoeff());
      }
    }
    benchmark::DoNotOptimize(joint);
  }
  if (capped) state.SkipWithError("a blend was capped: tolerances no longer equal");
  state.counters["tolerance_mm"] = geometry_tolerance[which];
  state.counters["deviation_mm"] = set.diagnostics.max_deviation;
  state.counters["blend_delta_mm"] = blend_delta;
  state.counters["peak_curvature"] = reported;
  state.counters["peak_curvature_sampled"] = sampled;
  state.counters["peak_joint_acc"] = joint;
}

const bool registered = [] {
  for (int c = 0; c < 4; ++c)
    benchmark::RegisterBenchmark((std::string("BM_build/ours/") + case_names[c]).c_str(),
                                 BM_build_ours, c);
  const std::pair<BlendShape, const char*> shapes[3] = {{BlendShape::parabola, "parabola"},
                                                        {BlendShape::circular, "circular"},
                                                        {BlendShape::rational, "rational"}};
  for (int c : {1, 0})
    for (const auto& [shape, name] : shapes)
      benchmark::RegisterBenchmark(
          (std::string("BM_geometry/") + name + "/" + case_names[c]).c_str(), BM_geometry_ours, c,
          shape)
          ->Iterations(1);
  return true;
}();

}  // namespace
