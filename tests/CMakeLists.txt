find_package(GTest REQUIRED)
include(GoogleTest)

# steadyfeed_add_test(name SOURCES ...): one GoogleTest executable, registered test by test.
function(steadyfeed_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE steadyfeed::steadyfeed GTest::gtest_main ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    STEADYFEED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STEADYFEED_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus")
  steadyfeed_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

steadyfeed_add_test(test_segments SOURCES core/test_bezier.cpp core/test_rational_bezier.cpp
                                          core/test_arc_length.cpp core/test_arc_length_inverse.cpp)
steadyfeed_add_test(test_gcode SOURCES io/test_gcode.cpp io/test_gcode_corpus.cpp)
target_include_directories(test_gcode PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the private lexer
# yaml-cpp: the test reads config/default.yaml on its own, not through the loader it checks.
steadyfeed_add_test(test_config SOURCES io/test_config.cpp LIBS yaml-cpp)
steadyfeed_add_test(test_machine_import SOURCES io/test_machine_import.cpp)
steadyfeed_add_test(test_path SOURCES plan/test_path_builder.cpp core/test_huge_pages.cpp)
steadyfeed_add_test(test_stepper SOURCES core/test_stepper.cpp)
steadyfeed_add_test(test_g2_blend SOURCES core/test_g2_blend.cpp)
steadyfeed_add_test(test_interpolator SOURCES core/test_interpolator.cpp
                                       support/counting_allocator.cpp)
steadyfeed_add_test(test_degenerate SOURCES plan/test_degenerate.cpp)
steadyfeed_add_test(test_program SOURCES io/test_program.cpp)
steadyfeed_add_test(test_program_window SOURCES io/test_program_window.cpp)
steadyfeed_add_test(test_speed_plan SOURCES plan/test_speed_plan.cpp)
steadyfeed_add_test(test_s_curve SOURCES plan/test_s_curve.cpp)
steadyfeed_add_test(test_setpoint_writer SOURCES io/test_setpoint_writer.cpp io/test_shortest_double.cpp
                                                  io/test_file_output.cpp)
if(TARGET planner_cli)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(ZLIB REQUIRED)
  steadyfeed_add_test(test_cli SOURCES cli/test_cli.cpp cli/test_plot.cpp LIBS nlohmann_json::nlohmann_json ZLIB::ZLIB)
  # GCC 12 reports maybe-uninitialized inside libstdc++'s std::regex compiler at -O1 with the
  # sanitizers (a false positive in <bits/regex_automaton.h>, not in our code).
  set_source_files_properties(cli/test_plot.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
  target_compile_definitions(test_cli PRIVATE PLANNER_CLI="$<TARGET_FILE:planner_cli>")
  add_dependencies(test_cli planner_cli)
  steadyfeed_add_test(test_machine_cli SOURCES cli/test_machine_cli.cpp
                      LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(test_machine_cli PRIVATE PLANNER_CLI="$<TARGET_FILE:planner_cli>")
  add_dependencies(test_machine_cli planner_cli)
endif()
steadyfeed_add_test(test_feasibility SOURCES plan/test_path_samples.cpp plan/test_brent.cpp
                                              plan/test_machine_limits.cpp plan/test_limit_scan.cpp
                                              plan/test_max_speed.cpp plan/test_binding_samples.cpp
                                              plan/test_speed_choice.cpp plan/test_polyline_split.cpp
                                              plan/test_ramp_bounds.cpp
                                              plan/test_g2_feasibility.cpp)
# One translation unit: the ten files share the planning headers, which dominate their compile
# time (about 120 s each under the sanitizers when built apart).
set_target_properties(test_feasibility PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
steadyfeed_add_test(test_realtime_alloc SOURCES core/test_realtime_alloc.cpp
                                                 support/counting_allocator.cpp)
steadyfeed_add_test(test_kinematics SOURCES core/test_kinematics.cpp support/counting_allocator.cpp)

# Firmware builds without exceptions or RTTI: the real-time headers must compile and run there.
add_executable(test_realtime_no_exceptions core/realtime_no_exceptions.cpp)
target_link_libraries(test_realtime_no_exceptions PRIVATE steadyfeed::core)
target_compile_options(test_realtime_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
steadyfeed_set_warnings(test_realtime_no_exceptions)
add_test(NAME realtime_no_exceptions COMMAND test_realtime_no_exceptions)
add_executable(test_realtime_kinematics core/realtime_kinematics.cpp)
target_link_libraries(test_realtime_kinematics PRIVATE steadyfeed::core)
target_compile_options(test_realtime_kinematics PRIVATE -fno-exceptions -fno-rtti)
steadyfeed_set_warnings(test_realtime_kinematics)
add_test(NAME realtime_kinematics COMMAND test_realtime_kinematics)

# The installed package works for a consumer: install into a scratch prefix, then configure and
# build tests/consumer against it, with this build's compiler flags (a sanitizer build's library
# needs its runtime in the consumer's link).
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX=${CMAKE_CXX_COMPILER}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600)

# The core stands alone: every core header compiles by itself without exceptions or RTTI, with
# only Eigen and the core folder on the include path (a staged copy of the tree holding nothing
# else), so a core header that includes a planning or I/O header fails the build.
# A build check, not a test: the sanitizer build leaves it to the release build (18 more units).
option(STEADYFEED_CORE_ALONE_CHECK "Compile every core header alone" ON)
if(STEADYFEED_CORE_ALONE_CHECK)
set(core_alone_root ${CMAKE_CURRENT_BINARY_DIR}/core_alone/include)
file(MAKE_DIRECTORY ${core_alone_root}/steadyfeed)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/steadyfeed/core ${core_alone_root}/steadyfeed/core
     SYMBOLIC)
file(GLOB core_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/steadyfeed/core/*.hpp)
set(core_alone_sources)
foreach(header ${core_headers})
  get_filename_component(name ${header} NAME_WE)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/core_alone/${name}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"steadyfeed/core/${name}.hpp\"\n")
  list(APPEND core_alone_sources ${source})
endforeach()
add_library(core_headers_alone OBJECT ${core_alone_sources})
target_include_directories(core_headers_alone PRIVATE ${core_alone_root})
target_link_libraries(core_headers_alone PRIVATE Eigen3::Eigen)
target_compile_options(core_headers_alone PRIVATE -fno-exceptions -fno-rtti)
steadyfeed_set_warnings(core_headers_alone)
endif()
# ... and includes none of the standard headers that bring strings, streams or exceptions.
add_test(NAME core_headers_include_no_strings
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${PROJECT_SOURCE_DIR}/include/steadyfeed/core
          -P ${CMAKE_CURRENT_SOURCE_DIR}/core/check_core_includes.cmake)

# The streaming example's queue stays within its mark (5000) and two windows' setpoints (about
# 2 x 1024 x 24) over a 20000-vertex helix of 471199 setpoints.
if(TARGET example_stream)
  add_test(NAME example_stream COMMAND example_stream)
  set_tests_properties(example_stream PROPERTIES
    PASS_REGULAR_EXPRESSION "471199 setpoints; the queue was never above [1-5]?[0-9][0-9][0-9][0-9]\n")
endif()

# The README's library example runs to the end of its path.
if(TARGET example_tick_api)
  add_test(NAME example_tick_api COMMAND example_tick_api)
  set_tests_properties(example_tick_api PROPERTIES PASS_REGULAR_EXPRESSION "finished at rest")
endif()
