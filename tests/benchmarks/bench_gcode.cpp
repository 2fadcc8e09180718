// Throughput of the G-code front end on real slicer output, read from memory.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

#include "steadyfeed/io/gcode.hpp"

namespace {

std::string load(const std::string& relative) {
  std::ifstream in(std::string(STEADYFEED_CORPUS_DIR) + "/" + relative, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Counts what arrives so that the reader's output is consumed, as the CLI would.
class CountingSink : public steadyfeed::RunSink {
 public:
  void on_run(steadyfeed::Run&& run) override { vertices_ += run.vertices.size(); }
  std::size_t vertices() const { return vertices_; }

 private:
  std::size_t vertices_ = 0;
};

void BM_gcode_parse(benchmark::State& state, const char* relative) {
  const std::string text = load(relative);
  if (text.empty()) {
    state.SkipWithError("corpus file missing");
    return;
  }
  steadyfeed::GcodeReader reader;
  for (auto _ : state) {
    std::istringstream in(text);
    CountingSink sink;
    const steadyfeed::GcodeSummary summary = reader.read(in, relative, sink);
    benchmark::DoNotOptimize(summary.final_e);
    benchmark::DoNotOptimize(sink.vertices());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(text.size()));
}
BENCHMARK_CAPTURE(BM_gcode_parse, benchy, "slicer/gcode-preview/benchy.gcode")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gcode_parse, bp_case, "slicer/OctoPrint/bp_case.gcode")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_gcode_parse, screw_arcs, "arcs/gcode-preview/screw.gcode")
    ->Unit(benchmark::kMillisecond);

}  // namespace
