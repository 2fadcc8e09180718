# Planning-time code that allocates and may throw; never called per servo tick.
add_library(steadyfeed_io STATIC
  config.cpp
  direct_file_writer.cpp
  gcode_arc.cpp
  gcode_lexer.cpp
  gcode_reader.cpp
  klipper_config.cpp
  klipper_ini.cpp
  machine_setup.cpp
  marlin_delta.cpp
  point_list.cpp
  program.cpp
  program_window.cpp
  setpoint_writer.cpp
  shortest_double.cpp
  threaded_csv_writer.cpp
)
add_library(steadyfeed::io ALIAS steadyfeed_io)
target_link_libraries(steadyfeed_io PUBLIC steadyfeed_core Threads::Threads PRIVATE yaml-cpp fmt::fmt)
# Private headers (the G-code lexer and arc expansion) sit beside the sources.
target_include_directories(steadyfeed_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(steadyfeed_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
steadyfeed_set_warnings(steadyfeed_io)
