# usv-mpc: one MPC solve + analysis as JSON (host tool; does I/O, not part of usv_control).
add_executable(usv-mpc usv_mpc.cpp)
target_link_libraries(usv-mpc PRIVATE usv_control usv_warnings)
install(TARGETS usv-mpc RUNTIME DESTINATION bin)
# Its tests are registered in tests/control/CMakeLists.txt (after enable_testing()).
