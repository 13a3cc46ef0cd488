# make bench: Google Benchmark, fixed point beside its double counterpart. No assertions on time.
# Every tests/bench/bench_*.cpp is part of hlad-bench.
find_package(benchmark REQUIRED)
file(GLOB HLAD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(hlad-bench ${HLAD_BENCH_SOURCES})
target_link_libraries(hlad-bench PRIVATE benchmark::benchmark benchmark::benchmark_main hlad_firmware
                      hlad_reference)
hlad_host_target(hlad-bench)
file(GLOB HLAD_BENCH_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(module ${HLAD_BENCH_MODULES})
  include(${module})
endforeach()
