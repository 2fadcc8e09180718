# libFuzzer targets (issue 9). Clang only. For coverage of the library itself, configure the whole
# build directory with CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined (run_smoke.sh
# does); otherwise the flags are added to steadyfeed_io here.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "STEADYFEED_BUILD_FUZZERS needs clang (libFuzzer); no fuzz targets are built")
  return()
endif()

set(STEADYFEED_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(STATUS "steadyfeed fuzzers: instrumenting steadyfeed_io (CMAKE_CXX_FLAGS lacks it)")
  target_compile_options(steadyfeed_io PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()

# steadyfeed_add_fuzzer(name): one libFuzzer executable from name.cpp.
function(steadyfeed_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE steadyfeed::steadyfeed)
  target_compile_options(${name} PRIVATE ${STEADYFEED_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE ${STEADYFEED_FUZZ_SANITIZERS})
  steadyfeed_set_warnings(${name})
endfunction()

steadyfeed_add_fuzzer(fuzz_gcode)
steadyfeed_add_fuzzer(fuzz_config)
steadyfeed_add_fuzzer(fuzz_path)
steadyfeed_add_fuzzer(fuzz_program)
