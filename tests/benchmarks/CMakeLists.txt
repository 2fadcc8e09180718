# One Google Benchmark binary for every measurement, so that figures compare within one run.
find_package(benchmark REQUIRED)
add_executable(steadyfeed_bench
  bench_gcode.cpp
  bench_segments.cpp
)
target_link_libraries(steadyfeed_bench PRIVATE steadyfeed::steadyfeed benchmark::benchmark_main)
target_compile_definitions(steadyfeed_bench PRIVATE
  STEADYFEED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEADYFEED_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus")
steadyfeed_set_warnings(steadyfeed_bench)
