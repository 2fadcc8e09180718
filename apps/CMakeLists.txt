# Applications: planner_cli, and examples added below it.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# planner_cli: G-code in, joint setpoints out. CLI11 and nlohmann-json are used here only.
add_executable(planner_cli
  planner_cli/planner_cli.cpp
  planner_cli/planner_cli_input.cpp
  planner_cli/planner_cli_report.cpp
  planner_cli/plot_collector.cpp
  planner_cli/plot_envelope.cpp
  planner_cli/plot_layers.cpp
  planner_cli/plot_layers_panel.cpp
  planner_cli/plot_path_draw.cpp
  planner_cli/plot_path_panel.cpp
  planner_cli/plot_selection.cpp
  planner_cli/plot_summary_panel.cpp
  planner_cli/plot_time_panels.cpp
  planner_cli/plot_trace.cpp
  planner_cli/plot_trace_feed.cpp
  planner_cli/svg_plot.cpp
  planner_cli/svg_writer.cpp
)
target_link_libraries(planner_cli PRIVATE steadyfeed::steadyfeed CLI11::CLI11
                                          nlohmann_json::nlohmann_json fmt::fmt)
steadyfeed_set_warnings(planner_cli)

# The examples; the sanitizer build leaves them to the release build, which runs them.
option(STEADYFEED_BUILD_EXAMPLES "Build the examples" ON)
if(NOT STEADYFEED_BUILD_EXAMPLES)
  return()
endif()

# Example 1: the paper's paths, corner diagnostics and ripple (core library only).
add_executable(example_paper examples/example_paper.cpp)
target_link_libraries(example_paper PRIVATE steadyfeed::core)
steadyfeed_set_warnings(example_paper)

# Example: the paper's circle on a linear delta, joint acceleration peaks and max constant speed.
add_executable(example_delta_circle examples/example_delta_circle.cpp)
target_link_libraries(example_delta_circle PRIVATE steadyfeed::steadyfeed)
steadyfeed_set_warnings(example_delta_circle)

# Example: the README's library example, the tick API through a delta.
add_executable(example_tick_api examples/example_tick_api.cpp)
target_link_libraries(example_tick_api PRIVATE steadyfeed::core)
steadyfeed_set_warnings(example_tick_api)

# Example: host code that pushes a long run in pieces and takes one setpoint per servo tick.
add_executable(example_stream examples/example_stream.cpp)
target_link_libraries(example_stream PRIVATE steadyfeed::steadyfeed)
steadyfeed_set_warnings(example_stream)
