# Benchmarks of control/ (Google Benchmark). ctest runs each once as a smoke test (label
# bench); run the executables directly for figures (see docs/control.md).
if(NOT TARGET benchmark::benchmark)
  return()
endif()
add_executable(bench_mpc bench_mpc.cpp)
target_link_libraries(bench_mpc PRIVATE usv_control usv_test_mpc_reference benchmark::benchmark usv_test_alloc_counter usv_warnings)
target_include_directories(bench_mpc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../control)
add_test(NAME bench_mpc_smoke COMMAND bench_mpc --benchmark_min_time=0.002)
set_tests_properties(bench_mpc_smoke PROPERTIES LABELS "bench" TIMEOUT 300)
usv_release_stage_needs(bench_mpc)

# Per-state instruction counts (scripts/callgrind-states.sh). Needs valgrind's client
# request header, which the valgrind package installs.
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h USV_HAVE_CALLGRIND_H)
if(USV_HAVE_CALLGRIND_H)
  add_executable(solve_states solve_states.cpp)
  target_link_libraries(solve_states PRIVATE usv_control usv_test_mpc_reference usv_warnings)
  target_include_directories(solve_states PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../control)
  # Outside valgrind the client requests are no-ops: the smoke run checks the tool works
  # and every state is certified (exit status 3 otherwise).
  add_test(NAME solve_states_smoke COMMAND solve_states 1 1 auto 20/20)
  set_tests_properties(solve_states_smoke PROPERTIES LABELS "bench" TIMEOUT 120)
  # The closed-loop sequence (warm-started replay), and one tick of it alone.
  add_test(NAME solve_states_sequence_smoke COMMAND solve_states 2 1 auto 60/10)
  add_test(NAME solve_states_sequence_one_tick COMMAND solve_states 2 1 auto 20/20 742)
  set_tests_properties(solve_states_sequence_smoke solve_states_sequence_one_tick
                       PROPERTIES LABELS "bench" TIMEOUT 120)
  usv_release_stage_needs(solve_states)
  # The risk rollout's cost per obstacle (scripts/callgrind-risk.sh); the smoke runs check
  # that each case comes out as named (exit status 3 otherwise).
  add_executable(risk_cost risk_cost.cpp)
  target_link_libraries(risk_cost PRIVATE usv_control usv_warnings)
  add_test(NAME risk_cost_out_smoke COMMAND risk_cost out 16)
  add_test(NAME risk_cost_engaged_smoke COMMAND risk_cost engaged 16)
  set_tests_properties(risk_cost_out_smoke risk_cost_engaged_smoke PROPERTIES LABELS "bench"
                                                                              TIMEOUT 60)
  usv_release_stage_needs(risk_cost)
endif()
