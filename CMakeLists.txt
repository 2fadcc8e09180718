cmake_minimum_required(VERSION 3.25)

project(steadyfeed VERSION 0.1.0 DESCRIPTION "Constant-speed tool paths for deposition processes"
        LANGUAGES CXX)

# Options default to on only when steadyfeed is the top-level project, so that a parent project
# that adds us with add_subdirectory() builds the library alone.
option(STEADYFEED_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(STEADYFEED_BUILD_APPS "Build planner_cli and the examples" ${PROJECT_IS_TOP_LEVEL})
option(STEADYFEED_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(STEADYFEED_BUILD_FUZZERS "Build libFuzzer targets (clang only)" OFF)
option(STEADYFEED_WERROR "Treat compiler warnings as errors" OFF)
option(STEADYFEED_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/Warnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# steadyfeed::core: the header-only real-time part (segments, path, stepper, kinematics).
add_library(steadyfeed_core INTERFACE)
add_library(steadyfeed::core ALIAS steadyfeed_core)
target_include_directories(steadyfeed_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(steadyfeed_core INTERFACE Eigen3::Eigen)
target_compile_features(steadyfeed_core INTERFACE cxx_std_17)
set_target_properties(steadyfeed_core PROPERTIES EXPORT_NAME core)

# steadyfeed::io: compiled planning-time code (G-code parsing, YAML configuration).
add_subdirectory(src)

# steadyfeed::steadyfeed: everything a host program links.
add_library(steadyfeed INTERFACE)
add_library(steadyfeed::steadyfeed ALIAS steadyfeed)
target_link_libraries(steadyfeed INTERFACE steadyfeed_core steadyfeed_io)

if(STEADYFEED_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(STEADYFEED_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(STEADYFEED_BUILD_BENCHMARKS)
  add_subdirectory(tests/benchmarks)
endif()

if(STEADYFEED_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(STEADYFEED_INSTALL)
  include(cmake/Install.cmake)
endif()
