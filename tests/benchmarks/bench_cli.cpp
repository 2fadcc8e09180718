// Throughput of planner_cli's output path: CSV row formatting into memory, and a whole 10 MB
// program (parse, plan, step, kinematics, format, write) into a file. Rows per second via
// SetItemsProcessed; the whole-program cases use wall time, since two threads share the work.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>

#include "steadyfeed/io/program.hpp"
#include "steadyfeed/io/setpoint_writer.hpp"
#include "steadyfeed/io/threaded_csv_writer.hpp"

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

// The case: a 10 MB slicer file to CSV. The corpus's slicer files are concatenated (in
// a fixed order, repeating) until the text reaches 10 MB, then planned on the Cartesian machine
// (their beds do not fit the default delta) and written as CSV to a real file, through
// CsvWriter (one thread) and ThreadedCsvWriter (planner_cli's, two threads) for the ratio.
const std::string& ten_megabytes_of_gcode() {
  static const std::string text = [] {
    const char* files[] = {"slicer/OctoPrint/bp_case.gcode", "slicer/Printrun/testgeometry.gcode",
                           "slicer/gcode-preview/benchy.gcode",
                           "slicer/gcode-preview/puzzle_all.gcode",
                           "slicer/gcode-preview/svelte-demo/benchy.gcode"};
    std::string all;
    for (std::size_t k = 0; all.size() < 10'000'000; ++k) {
      std::ifstream in(std::string(STEADYFEED_CORPUS_DIR) + "/" + files[k % 5], std::ios::binary);
      std::ostringstream one;
      one << in.rdbuf();
      if (one.str().empty()) return std::string();
      all += one.str();
      all += '\n';
    }
    return all;
  }();
  return text;
}

template <typename Writer>
void BM_cli_csv(benchmark::State& state) {
  const std::string& gcode_text = ten_megabytes_of_gcode();
  if (gcode_text.empty()) {
    state.SkipWithError("corpus files missing");
    return;
  }
  Config config = default_config();
  config.machine.kinematics = Kinematics::cartesian;
  const Machine machine = make_machine(config.machine);
  const std::string path = std::string(STEADYFEED_BINARY_DIR) + "/bench_cli_output.csv";
  std::int64_t rows = 0;
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    FileOutput out(path, config.output.direct_io ? FileWriteMode::direct : FileWriteMode::buffered);
    Writer writer(out);
    ProgramPlanner planner(program_settings(config, "10MB.gcode"), machine, writer);
    GcodeReader reader(parse_options(config));
    std::istringstream gcode(gcode_text);
    reader.read(gcode, "10MB.gcode", planner);
    if constexpr (std::is_same_v<Writer, ThreadedCsvWriter>) {
      writer.finish();
      state.counters["caller_share"] = writer.caller_share();
    }
    out.close();
    bytes = out.bytes();
    rows += static_cast<std::int64_t>(planner.totals().ticks);
  }
  std::remove(path.c_str());
  state.SetItemsProcessed(rows);
  state.counters["input_MB"] = static_cast<double>(gcode_text.size()) / 1e6;
  state.counters["output_MB"] = static_cast<double>(bytes) / 1e6;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["max_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1e3;
}
BENCHMARK(BM_cli_csv<CsvWriter>)
    ->Name("BM_cli_csv/one_thread/10MB")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_cli_csv<ThreadedCsvWriter>)
    ->Name("BM_cli_csv/threaded/10MB")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
