// Long runs through the moving window (ProgramSettings::window_vertices): the vase-mode
// helix pushed in a piece at a time, as planner_cli reads a point list, or as host code feeds a
// controller through SetpointQueue. Per vertex and per tick (time over vertices or ticks pushed
// through), the time to the first setpoint, and the heap in use (glibc's mallinfo2, sampled
// every 10^4 ticks), which must not grow with the run.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "helix.hpp"
#include "steadyfeed/io/program.hpp"
#include "steadyfeed/io/setpoint_queue.hpp"

namespace {

using namespace steadyfeed;

// Counts ticks and samples the heap in use; optionally stops the planner at the first tick by
// throwing.
struct CountTicks final : TickSink {
  std::uint64_t ticks = 0;
  std::size_t heap_peak = 0;  // [bytes]
  bool stop_at_first = false;
  struct First {};
  void on_tick(const TickRecord&) override {
    if (ticks++ % 10000 == 0) {
      const struct mallinfo2 m = mallinfo2();
      heap_peak = std::max(heap_peak, m.uordblks + m.hblkhd);
    }
    if (stop_at_first) throw First{};
  }
};

// Arg: vertices. Items are vertices; the tick rate is a counter.
void BM_window_helix(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Machine machine = make_machine(default_config().machine);
  std::uint64_t ticks = 0;
  std::size_t heap = 0;
  for (auto _ : state) {
    CountTicks sink;
    ProgramPlanner planner(test::helix_settings(1024), machine, sink);
    test::push_helix(planner, n, 1024);
    ticks += sink.ticks;
    heap = std::max(heap, sink.heap_peak);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["ticks_per_s"] =
      benchmark::Counter(static_cast<double>(ticks), benchmark::Counter::kIsRate);
  state.counters["heap_MB"] = static_cast<double>(heap) / 1e6;
}
BENCHMARK(BM_window_helix)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// The push/pull API as apps/examples/example_stream.cpp uses it: pieces of 256 vertices are
// pushed while fewer than 5000 setpoints are queued, and one setpoint is popped per pass, the
// controller's tick. Arg: vertices. Items are vertices; the tick rate is a counter, and the
// longest the queue got (its back-pressure bound) another.
void BM_queue_helix(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  constexpr std::size_t piece = 256, mark = 5000;  // [count]
  const Machine machine = make_machine(default_config().machine);
  std::uint64_t ticks = 0;
  std::size_t longest = 0, heap = 0;
  for (auto _ : state) {
    SetpointQueue queue;
    ProgramPlanner planner(test::helix_settings(1024), machine, queue);
    std::vector<ListedPoint> points;
    std::size_t next = 0;
    TickRecord r;
    for (;;) {
      while (queue.size() < mark && next < n) {
        points.clear();
        for (const std::size_t end = std::min(next + piece, n); next < end; ++next)
          points.push_back(test::helix_point(next));
        planner.plan_points(points, next < n);
      }
      longest = std::max(longest, queue.size());
      if (!queue.pop(r)) break;
      if (ticks++ % 10000 == 0) {
        const struct mallinfo2 m = mallinfo2();
        heap = std::max(heap, m.uordblks + m.hblkhd);
      }
    }
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["ticks_per_s"] =
      benchmark::Counter(static_cast<double>(ticks), benchmark::Counter::kIsRate);
  state.counters["queue_max"] = static_cast<double>(longest);
  state.counters["heap_MB"] = static_cast<double>(heap) / 1e6;
}
BENCHMARK(BM_queue_helix)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// Time from the first push to the first setpoint of a 10^6-vertex helix (the planner is stopped
// there, so the rest of the helix is never generated).
void BM_window_first_setpoint(benchmark::State& state) {
  const Machine machine = make_machine(default_config().machine);
  for (auto _ : state) {
    CountTicks sink;
    sink.stop_at_first = true;
    ProgramPlanner planner(test::helix_settings(1024), machine, sink);
    try {
      test::push_helix(planner, 1000000, 1024);
    } catch (const CountTicks::First&) {
    }
    if (sink.ticks != 1) state.SkipWithError("no setpoint");
  }
}
BENCHMARK(BM_window_first_setpoint)->Unit(benchmark::kMillisecond);

}  // namespace
