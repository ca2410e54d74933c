# Tests of control/ (labels unit;control: the float preset runs label control).
# The directory property labels every test here and below with "control", including the
# ones gtest_discover_tests adds (its PROPERTIES cannot carry a list: only the first item
# of "unit;control" reached the tests).
set_property(DIRECTORY APPEND PROPERTY LABELS control)
# The long-double references (mpc_reference.hpp), compiled once for every test and bench.
add_library(usv_test_mpc_reference STATIC mpc_reference.cpp)
target_include_directories(usv_test_mpc_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(usv_test_mpc_reference PUBLIC usv_control PRIVATE usv_warnings)
set_property(SOURCE mpc_reference.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
if(USV_SCALAR_FLOAT)
  set_property(SOURCE mpc_reference.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-double-promotion)
endif()

function(usv_control_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE usv_control usv_test_mpc_reference GTest::gtest_main
                                        usv_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # GCC 12 -O2 reports Eigen-internal null dereferences in the dynamic-size long double
  # references (false positives inside Eigen's packet math); control/ itself keeps them.
  set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
  if(USV_SCALAR_FLOAT)
    # The references are long double: float -> long double promotions are intended there.
    # (a source property: it comes after usv_warnings' -Wdouble-promotion on the line)
    set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS -Wno-double-promotion)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit)
endfunction()

usv_control_test(test_control_model test_model.cpp)
usv_control_test(test_control_prediction test_prediction.cpp)
usv_control_test(test_control_solver test_solver.cpp)
usv_control_test(test_control_analysis test_analysis.cpp)
usv_control_test(test_control_no_alloc test_no_alloc.cpp)
usv_control_test(test_control_cpa test_cpa.cpp)
usv_control_test(test_control_colreg test_colreg.cpp)
# Bit-for-bit comparisons of two forms of a computation where the build rounds as written
# (top-level CMakeLists.txt), agreement to rounding elsewhere.
foreach(t test_control_solver test_control_colreg)
  target_compile_definitions(${t} PRIVATE USV_ROUNDS_AS_WRITTEN=${USV_ROUNDS_AS_WRITTEN})
endforeach()
usv_control_test(test_control_identify test_identify.cpp)
target_link_libraries(test_control_no_alloc PRIVATE usv_test_alloc_counter)
# It defines EIGEN_RUNTIME_NO_MALLOC before Eigen: no precompiled header (cmake/Pch.cmake).
set_target_properties(test_control_no_alloc PROPERTIES USV_NO_PCH ON)

# usv-mpc (control/tools): a certified solve, --help, and bad input rejected.
if(TARGET usv-mpc)
  add_test(NAME usv_mpc_solve
           COMMAND usv-mpc --Np 60 --Nc 10 --speed 2 --state 0,0.3,8,0 --rate-limit-degps 30
                   --u-prev-deg 5 --risk 0.5)
  set_tests_properties(usv_mpc_solve PROPERTIES LABELS "unit;control"
                       PASS_REGULAR_EXPRESSION "\"certified\": true")
  foreach(m primal das das-qr)
    add_test(NAME usv_mpc_solve_${m}
             COMMAND usv-mpc --Np 20 --Nc 20 --state 0.3,1,10,0 --rate-limit-degps 30 --method ${m})
    set_tests_properties(usv_mpc_solve_${m} PROPERTIES LABELS "unit;control"
                         PASS_REGULAR_EXPRESSION "\"certified\": true")
  endforeach()
  add_test(NAME usv_mpc_help COMMAND usv-mpc --help)
  set_tests_properties(usv_mpc_help PROPERTIES LABELS "unit;control" PASS_REGULAR_EXPRESSION "--rate-limit-degps")
  # Bad input: exit status exactly 2 with a message on stderr.
  # Out-of-range values are refused with their range (a state of 1e308 solved to nan and
  # was printed as "optimal"; a previous rudder beyond the limit was clamped silently; a
  # tiny K was called "not a finite number").
  foreach(bad "--Np|7|--Nc|3|--state|0,0,0,0" "--state|0,0,1" "--speed|fast|--state|0,0,0,0"
              "--K|-1|--state|0,0,0,0" "--bogus" "--state|0,0,0,0|--risk|1,2,x"
              "--state|0,0,0,0|--method|fast")
    string(MAKE_C_IDENTIFIER "${bad}" id)
    add_test(NAME usv_mpc_bad_${id}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:usv-mpc> "-DEMU=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     "-DARGS=${bad}" -DCODE=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
    set_tests_properties(usv_mpc_bad_${id} PROPERTIES LABELS "unit;control")
  endforeach()
  foreach(case "--state|1e308,1e308,1e308,1e308@r = 1e+308 out of range (accepted: -10 to 10 rad/s)"
               "--state|0,0,0,0|--u-prev-deg|90@beyond the rudder limit (accepted: -30 to 30 deg"
               "--state|0,0,0,0|--K|1e-308@--K: out of range: '1e-308' (accepted: from 0.01 to 10 1/s)"
               "--state|0,0,0,0|--R|5e-324@--R: out of range: '5e-324' (accepted: from 1e-06 to 1000000)")
    string(FIND "${case}" "@" at)
    string(SUBSTRING "${case}" 0 ${at} args)
    math(EXPR at "${at} + 1")
    string(SUBSTRING "${case}" ${at} -1 want)
    string(MAKE_C_IDENTIFIER "${args}" id)
    add_test(NAME usv_mpc_range_${id}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:usv-mpc> "-DEMU=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     "-DARGS=${args}" -DCODE=2 "-DWANT=${want}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
    set_tests_properties(usv_mpc_range_${id} PROPERTIES LABELS "unit;control")
  endforeach()
  # Always valid JSON: Hildreth stopped at its cap has no KKT residual (it was printed as
  # inf); it is null, listed in non_finite, and the status says the cap was hit.
  add_test(NAME usv_mpc_json_hildreth_cap
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:usv-mpc> "-DEMU=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   "-DARGS=--method|hildreth|--state|0.3,1,10,0|--rate-limit-degps|30|--Np|20|--Nc|20"
                   -DCODE=0 "-DSTATUS=iteration cap hit, feasible fallback" -DNULL_KEY=kkt_residual
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/usv_mpc_json.cmake)
  add_test(NAME usv_mpc_json_certified
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:usv-mpc> "-DEMU=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   "-DARGS=--state|0.3,1,10,0|--rate-limit-degps|30|--Np|20|--Nc|20"
                   -DCODE=0 -DSTATUS=optimal -P ${CMAKE_CURRENT_SOURCE_DIR}/usv_mpc_json.cmake)
  set_tests_properties(usv_mpc_json_hildreth_cap usv_mpc_json_certified PROPERTIES
                       LABELS "unit;control")
endif()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/guidance/CMakeLists.txt")
  add_subdirectory(guidance)
endif()
