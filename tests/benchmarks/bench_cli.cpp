// Throughput of planner_cli's output path: CSV row formatting into memory, and whole programs
// (plan, step, kinematics, format) into a memory sink. Rows per second via SetItemsProcessed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "steadyfeed/program.hpp"
#include "steadyfeed/setpoint_writer.hpp"

namespace {

using namespace steadyfeed;

void BM_csv_rows(benchmark::State& state) {
  MemoryOutput out;
  CsvWriter writer(out);
  TickRecord r;
  std::int64_t rows = 0;
  for (auto _ : state) {
    // Full-precision values, as the stepper produces them.
    r.t = static_cast<double>(rows) * 1e-3;
    r.s = 0.04 * static_cast<double>(rows) + 1.0 / 3.0;
    r.position = {20 * std::cos(r.s), 20 * std::sin(r.s), 0.3};
    r.speed = 40;
    r.joints = {226.88102609076856 + r.position.x() * 0.1, 230.1 - r.position.y() * 0.07,
                228.00000000000003 + r.s * 1e-3};
    r.e = 0.0331 * r.s;
    r.run = static_cast<std::uint64_t>(rows / 1000);
    writer.on_tick(r);
    if (out.text().size() > (1 << 24)) out.clear();
    ++rows;
  }
  state.SetItemsProcessed(rows);
}
BENCHMARK(BM_csv_rows);

void BM_program_gcode_csv(benchmark::State& state) {
  std::ifstream in(
      std::string(STEADYFEED_CORPUS_DIR) + "/slicer/gcode-preview/svelte-demo/benchy.gcode",
      std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().empty()) {
    state.SkipWithError("corpus file missing");
    return;
  }
  Config config = default_config();
  config.machine.kinematics = Kinematics::cartesian;
  const Machine machine = make_machine(config.machine);
  std::int64_t rows = 0;
  for (auto _ : state) {
    MemoryOutput out;
    struct Clearing final : TickSink {
      CsvWriter* w;
      MemoryOutput* o;
      void on_tick(const TickRecord& r) override {
        w->on_tick(r);
        if (o->text().size() > (1 << 24)) o->clear();
      }
    } sink;
    CsvWriter writer(out);
    sink.w = &writer;
    sink.o = &out;
    ProgramPlanner planner(program_settings(config, "benchy.gcode"), machine, sink);
    GcodeReader reader(parse_options(config));
    std::istringstream gcode(text.str());
    reader.read(gcode, "benchy.gcode", planner);
    rows += static_cast<std::int64_t>(planner.totals().ticks);
  }
  state.SetItemsProcessed(rows);
}
BENCHMARK(BM_program_gcode_csv)->Unit(benchmark::kMillisecond);

}  // namespace
