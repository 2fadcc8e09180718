// Cost of evaluating one segment: the building blocks of a tick.
#include <benchmark/benchmark.h>

#include <cmath>

#include "steadyfeed/core/arc_length.hpp"

namespace {

const steadyfeed::QuadraticBezier<3> corner(Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 0, 0),
                                            Eigen::Vector3d(std::cos(2.0), std::sin(2.0), 0));

void BM_segment_jet_parabola(benchmark::State& state) {
  double u = 0.1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(corner.jet(u));
    u = u > 0.9 ? 0.1 : u + 1e-3;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_segment_jet_parabola);

void BM_segment_arc_length_parabola(benchmark::State& state) {
  double u = 0.1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(steadyfeed::arc_length(corner, u));
    u = u > 0.9 ? 0.1 : u + 1e-3;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_segment_arc_length_parabola);

}  // namespace
