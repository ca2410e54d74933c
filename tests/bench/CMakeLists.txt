# Benchmarks of control/ (Google Benchmark). ctest runs each once as a smoke test (label
# bench); run the executables directly for figures (see docs/control.md).
if(NOT TARGET benchmark::benchmark)
  return()
endif()
add_executable(bench_mpc bench_mpc.cpp)
target_link_libraries(bench_mpc PRIVATE usv_control benchmark::benchmark usv_test_alloc_counter usv_warnings)
target_include_directories(bench_mpc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../control)
add_test(NAME bench_mpc_smoke COMMAND bench_mpc --benchmark_min_time=0.002)
set_tests_properties(bench_mpc_smoke PROPERTIES LABELS "bench" TIMEOUT 300)
