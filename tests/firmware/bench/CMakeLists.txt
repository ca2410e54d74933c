# One whole autopilot tick (label bench: smoke-run in ctest; full run by hand).
get_filename_component(USV_FW_SRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
add_executable(usv_fw_tick_bench tick_bench.cpp)
target_link_libraries(usv_fw_tick_bench PRIVATE usv_firmware usv_hal usv_nmea2000 usv_warnings
                                                benchmark::benchmark usv_test_alloc_counter)
target_compile_definitions(usv_fw_tick_bench PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}")
add_test(NAME firmware.tick.bench
         COMMAND usv_fw_tick_bench --benchmark_min_time=0.01 --benchmark_repetitions=1)
set_tests_properties(firmware.tick.bench PROPERTIES LABELS bench TIMEOUT 300)
# 100 whole ticks at the default horizons with 16 obstacles: fails on any heap allocation.
add_test(NAME firmware.tick.allocs COMMAND usv_fw_tick_bench --ticks=100 --obst=16)
set_tests_properties(firmware.tick.allocs PROPERTIES LABELS bench TIMEOUT 60)

# Real-time loop jitter (scripts/measure-jitter.sh runs it for 60 s; ctest smoke-runs 2 s).
add_executable(usv-fw-jitter jitter.cpp ${USV_FW_SRC_ROOT}/firmware/src/platform_linux.cpp)
target_link_libraries(usv-fw-jitter PRIVATE usv_firmware usv_hal usv_nmea2000 usv_warnings)
target_compile_definitions(usv-fw-jitter PRIVATE USV_SOURCE_DIR="${USV_FW_SRC_ROOT}")
add_test(NAME firmware.jitter.smoke COMMAND usv-fw-jitter 2)
set_tests_properties(firmware.jitter.smoke PROPERTIES LABELS bench TIMEOUT 60)
usv_release_stage_needs(usv_fw_tick_bench usv-fw-jitter)
