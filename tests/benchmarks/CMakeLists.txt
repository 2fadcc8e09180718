# One Google Benchmark binary for every measurement, so that figures compare within one run.
find_package(benchmark REQUIRED)
# Orocos KDL, the reference planner of issue 8; only this target uses it.
find_package(orocos_kdl REQUIRED)
add_executable(steadyfeed_bench
  bench_cli.cpp
  bench_gcode.cpp
  bench_segments.cpp
  bench_tick.cpp
  bench_path.cpp
  bench_kdl.cpp
  bench_window.cpp
)
target_link_libraries(steadyfeed_bench PRIVATE steadyfeed::steadyfeed benchmark::benchmark_main)
# The KDL config file defines variables, not an imported target.
target_link_libraries(steadyfeed_bench PRIVATE ${orocos_kdl_LIBRARIES})
target_include_directories(steadyfeed_bench SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# stepper_fixtures.hpp, the paths shared with the tests.
target_include_directories(steadyfeed_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(steadyfeed_bench PRIVATE
  STEADYFEED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEADYFEED_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  STEADYFEED_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus")
steadyfeed_set_warnings(steadyfeed_bench)

# Issue 20's random-corner figures (parabola against G2 blends); a plain program, run by hand:
# see tests/benchmarks/results/2026-12-17-g2.txt.
add_executable(steadyfeed_g2_corners g2_corners.cpp)
target_link_libraries(steadyfeed_g2_corners PRIVATE steadyfeed::steadyfeed)
steadyfeed_set_warnings(steadyfeed_g2_corners)
