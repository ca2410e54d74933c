# Tests of sim_host/: plant against closed forms, RK4 order, scenario validation (unit);
# every shipped scenario in lock-step over the loopback bus (closedloop); the paper
# scenarios host-in-the-loop over a real vcan (vcan).
if(NOT TARGET usv_sim)
  return()  # USV_BUILD_SIM=OFF (the float preset)
endif()
# A cross build (the board's) runs the golden closed-loop scenarios only, under its emulator:
# they show that the board's binary sends what the host's does, frame for frame. The rest of
# these tests check the simulator itself, which runs on the host: host-asan runs them.
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(usv_sim_unit_test
    plant_test.cpp
    maneuvering3dof_test.cpp
    scenario_test.cpp
    world_test.cpp
    metrics_test.cpp
    traffic_test.cpp)
  target_link_libraries(usv_sim_unit_test PRIVATE usv_sim usv_warnings GTest::gtest_main)
  if(USV_SIM_HAVE_BUS)
    target_sources(usv_sim_unit_test PRIVATE frames_test.cpp ais_test.cpp)
  endif()
  target_compile_definitions(usv_sim_unit_test PRIVATE
    USV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios"
    USV_COLREG_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios/colreg"
    USV_SIM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    USV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    USV_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  gtest_discover_tests(usv_sim_unit_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  usv_unity_build(usv_sim_unit_test)
endif()

if(NOT TARGET usv-sim OR NOT USV_SIM_HAVE_FIRMWARE)
  message(STATUS "tests/sim_host: usv-sim with the firmware not available; closed-loop tests skipped")
  return()
endif()

# Independent recomputation of the thresholds from a run's output files.
add_library(usv_sim_run_checks STATIC run_checks.cpp)
target_include_directories(usv_sim_run_checks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(usv_sim_run_checks PRIVATE usv_tomlpp usv_warnings)
add_executable(usv_sim_check_run check_run_main.cpp)
target_link_libraries(usv_sim_check_run PRIVATE usv_sim_run_checks usv_warnings)

set(USV_SIM_TEST_OUT "${CMAKE_CURRENT_BINARY_DIR}/out")
# The test runs usv-sim through a shell: a cross build's through its emulator (a wrapper).
if(CMAKE_CROSSCOMPILING_EMULATOR)
  set(USV_SIM_RUN "${CMAKE_CURRENT_BINARY_DIR}/usv-sim-emulated")
  string(JOIN " " _usv_emulator ${CMAKE_CROSSCOMPILING_EMULATOR})
  file(GENERATE OUTPUT "${USV_SIM_RUN}"
       CONTENT "#!/bin/sh\nexec ${_usv_emulator} \"$<TARGET_FILE:usv-sim>\" \"$@\"\n"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                        WORLD_READ WORLD_EXECUTE)
else()
  set(USV_SIM_RUN "$<TARGET_FILE:usv-sim>")
endif()
add_executable(usv_sim_closedloop_test closedloop_test.cpp)
target_link_libraries(usv_sim_closedloop_test PRIVATE usv_sim_run_checks usv_warnings GTest::gtest)
add_dependencies(usv_sim_closedloop_test usv-sim)
target_compile_definitions(usv_sim_closedloop_test PRIVATE
  USV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios"
  USV_SIM_EXE="${USV_SIM_RUN}"
  USV_TEST_OUT_DIR="${USV_SIM_TEST_OUT}"
  USV_GOLDEN_FILE="${CMAKE_CURRENT_SOURCE_DIR}/golden/trajectories.txt")
# The golden hashes are of x86_64 builds (SSE2, no FMA, so no contraction of a*b+c: the
# same rounding at -O1 and -O2). They apply wherever the build rounds as written
# (USV_ROUNDS_AS_WRITTEN: the board's aarch64 build too, with -ffp-contract=off; libm's
# sin, cos, atan2 and hypot give the same bits there); a target that fuses multiply-adds
# rounds differently and checks determinism run against run instead.
target_compile_definitions(usv_sim_closedloop_test PRIVATE
                           USV_GOLDEN_APPLIES=${USV_ROUNDS_AS_WRITTEN})

# One ctest test per shipped scenario. The -as-published ones are compared with their
# golden record only (their results are recorded in docs/scenarios.md, not asserted).
file(GLOB USV_SIM_SCENARIOS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/sim_host/scenarios/*.toml")
foreach(path ${USV_SIM_SCENARIOS})
  get_filename_component(name "${path}" NAME_WE)
  if(name MATCHES "-as-published$")
    add_test(NAME sim_closedloop.${name} COMMAND usv_sim_closedloop_test ${name} --golden-only)
  elseif(name MATCHES "^magnetic-compass-")
    # A magnetic compass with its variation known: must steer as the true-compass run does.
    add_test(NAME sim_closedloop.${name}
             COMMAND usv_sim_closedloop_test ${name} --like paper-2-single-obstacle)
  else()
    add_test(NAME sim_closedloop.${name} COMMAND usv_sim_closedloop_test ${name})
  endif()
  set_tests_properties(sim_closedloop.${name} PROPERTIES LABELS closedloop TIMEOUT 300)
endforeach()

if(NOT CMAKE_CROSSCOMPILING)
# Every scenario with sensor noise again with seeds 1-10 (the noise and wave streams): the
# rudder-wear and tracking limits must hold for the noise a user's boat gets, not only for
# the shipped seed. 0.1-0.2 s of usv-sim per seed on the host: 1.4-2.3 s per scenario.
foreach(path ${USV_SIM_SCENARIOS})
  get_filename_component(name "${path}" NAME_WE)
  file(READ "${path}" _usv_scenario_text)
  if(_usv_scenario_text MATCHES "\n(heading_noise_deg|rate_noise_dps|position_noise_m|velocity_noise_mps) *= *[0-9.]*[1-9]")
    add_test(NAME sim_closedloop_seeds.${name} COMMAND usv_sim_closedloop_test ${name} --seeds 1-10)
    set_tests_properties(sim_closedloop_seeds.${name} PROPERTIES LABELS closedloop TIMEOUT 300)
  endif()
endforeach()

# The COLREG scenarios (sim_host/scenarios/colreg, not in the golden record): other vessels
# known to the firmware only through the simulator's AIS transponder, the behaviour judged
# from the run by colreg_test.cpp. Those the firmware does not pass yet are registered
# DISABLED (ctest lists them as "Not Run (Disabled)"), each with its reason below, so a
# default ctest run stays green and the gap stays visible.
add_executable(usv_sim_colreg_test colreg_test.cpp)
target_link_libraries(usv_sim_colreg_test PRIVATE usv_sim_run_checks usv_tomlpp usv_warnings
                                                  GTest::gtest)
add_dependencies(usv_sim_colreg_test usv-sim)
target_compile_definitions(usv_sim_colreg_test PRIVATE
  USV_COLREG_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios/colreg"
  USV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim_host/scenarios"
  USV_SIM_EXE="$<TARGET_FILE:usv-sim>"
  USV_TEST_OUT_DIR="${USV_SIM_TEST_OUT}")
endif()

# One ctest test PREFIX.NAME (label closedloop) per scenario file NAME.toml of GLOB_DIR:
# COMMAND followed by SCENARIO_PREFIX + NAME, and by IDENTIFY_ARG for the identify-*
# scenarios. WHY_DISABLED: "NAME=why it cannot pass yet" entries, registered DISABLED with
# the reason printed at configure time.
function(usv_add_scenario_tests prefix)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "GLOB_DIR;SCENARIO_PREFIX;IDENTIFY_ARG"
                        "COMMAND;WHY_DISABLED")
  file(GLOB paths CONFIGURE_DEPENDS "${arg_GLOB_DIR}/*.toml")
  foreach(path ${paths})
    get_filename_component(name "${path}" NAME_WE)
    set(suffix "")
    if(name MATCHES "^identify-" AND arg_IDENTIFY_ARG)
      set(suffix "${arg_IDENTIFY_ARG}")
    endif()
    add_test(NAME ${prefix}.${name} COMMAND ${arg_COMMAND} ${arg_SCENARIO_PREFIX}${name} ${suffix})
    set_tests_properties(${prefix}.${name} PROPERTIES LABELS closedloop TIMEOUT 300)
    foreach(entry ${arg_WHY_DISABLED})
      if(entry MATCHES "^${name}=(.+)$")
        set_tests_properties(${prefix}.${name} PROPERTIES DISABLED TRUE)
        message(STATUS "${prefix}.${name} disabled: ${CMAKE_MATCH_1}")
      endif()
    endforeach()
  endforeach()
endfunction()

if(NOT CMAKE_CROSSCOMPILING)
# Scenario=why it cannot pass yet; a scenario not listed runs by default.
# colreg-crossing-port-gives-way passes without any AIS reading too (the USV only has to
# hold its course): it guards against a COLREG unit that acts where it must stand on.
set(USV_COLREG_WHY_DISABLED)
usv_add_scenario_tests(sim_colreg
  GLOB_DIR "${PROJECT_SOURCE_DIR}/sim_host/scenarios/colreg"
  COMMAND usv_sim_colreg_test
  WHY_DISABLED ${USV_COLREG_WHY_DISABLED})
# crossing-vessel (a sim_closedloop test too) is a rule 15 encounter.
add_test(NAME sim_colreg.crossing-vessel COMMAND usv_sim_colreg_test crossing-vessel)
set_tests_properties(sim_colreg.crossing-vessel PROPERTIES LABELS closedloop TIMEOUT 300)
# 200 generated encounters (usv_sim_colreg_test --random: one vessel from any direction at
# 0.3-2 times our speed on a near-collision course, our speed 1, 2 or 4 m/s): no hull
# touched, the clearance kept, no port turn where the rules forbid one, the goal reached in
# nine runs of ten. About 10 s on the host.
add_test(NAME sim_colreg.random-encounters COMMAND usv_sim_colreg_test --random 0-199)
set_tests_properties(sim_colreg.random-encounters PROPERTIES LABELS closedloop TIMEOUT 600)
# The same with two vessels each (--vessels 2; the one-vessel checks that two vessels can
# make contradictory are not asked). Not passed yet: registered DISABLED with the reason.
add_test(NAME sim_colreg.random-encounters-two-vessels
         COMMAND usv_sim_colreg_test --random 0-149 --vessels 2)
set_tests_properties(sim_colreg.random-encounters-two-vessels PROPERTIES LABELS closedloop
                     TIMEOUT 600 DISABLED TRUE)
message(STATUS "sim_colreg.random-encounters-two-vessels disabled: one case of 150 (two "
               "vessels faster than our 1 m/s, from port and from astern, neither giving way) "
               "comes within 7.7 m; no hull is touched (5 cases at dd59dc3)")
endif()

# The 3-DOF plant (sim_host/scenarios/plant3dof): CyberShip II's published manoeuvring
# model Froude-scaled to the SL-20Y. identify-3dof runs IDENTIFY on it with a board that
# allows the manoeuvre at 0.5 m/s (the host-sim board plus [identify] min_speed_mps = 0.3,
# generated so the two cannot drift apart) and checks that the other scenarios' [controller]
# K and T are what it identified; those then run the paper's and the obstacle scenes on the
# plant with that model, against the same thresholds and golden records as the others.
set(USV_BOARD_IDENTIFY_SLOW "${CMAKE_CURRENT_BINARY_DIR}/board-identify-slow.toml")
file(READ "${PROJECT_SOURCE_DIR}/boards/host-sim/board.toml" _usv_board_slow)
if(_usv_board_slow MATCHES "\\[identify\\]")
  message(FATAL_ERROR "boards/host-sim/board.toml has an [identify] table: board-identify-slow.toml "
                      "would repeat it")
endif()
file(WRITE "${USV_BOARD_IDENTIFY_SLOW}" "${_usv_board_slow}\n[identify]\nmin_speed_mps = 0.3\n")
# Scenario=why it cannot pass yet (registered DISABLED, as the COLREG ones above).
set(USV_PLANT3DOF_WHY_DISABLED)
usv_add_scenario_tests(sim_plant3dof
  GLOB_DIR "${PROJECT_SOURCE_DIR}/sim_host/scenarios/plant3dof"
  SCENARIO_PREFIX "plant3dof/"
  COMMAND usv_sim_closedloop_test
  IDENTIFY_ARG "${USV_BOARD_IDENTIFY_SLOW}"
  WHY_DISABLED ${USV_PLANT3DOF_WHY_DISABLED})

if(CMAKE_CROSSCOMPILING)
  return()
endif()

# The host-sim board with the AHRS (heading and rate of turn) trusted by its ISO NAME
# instead of by address 10. usv-sim's AHRS claims address 10 with the NAME the board gives
# (at its start and in answer to the autopilot's request), so a run with this board only
# steers if the claims reach the autopilot and its trust follows the NAME. Generated from
# the shipped board so the two cannot drift apart.
set(USV_BOARD_BY_NAME "${CMAKE_CURRENT_BINARY_DIR}/board-ahrs-by-name.toml")
file(READ "${PROJECT_SOURCE_DIR}/boards/host-sim/board.toml" _usv_board)
set(_usv_ahrs_name "\"0xC0788C00FFC01234\"")
string(REPLACE "heading = [10] " "heading = [${_usv_ahrs_name}] " _usv_by_name "${_usv_board}")
string(REPLACE "rate_of_turn = [10] " "rate_of_turn = [${_usv_ahrs_name}] " _usv_by_name
               "${_usv_by_name}")
string(REGEX MATCHALL "C0788C00FFC01234" _usv_hits "${_usv_by_name}")
list(LENGTH _usv_hits _usv_nhits)
if(NOT _usv_nhits EQUAL 2)
  message(FATAL_ERROR "boards/host-sim/board.toml: expected 'heading = [10] ' and "
                      "'rate_of_turn = [10] ' to make the by-NAME test board")
endif()
file(WRITE "${USV_BOARD_BY_NAME}" "${_usv_by_name}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${PROJECT_SOURCE_DIR}/boards/host-sim/board.toml")
add_test(NAME sim_closedloop_by_name.paper-2-single-obstacle
         COMMAND usv_sim_closedloop_test paper-2-single-obstacle ${USV_BOARD_BY_NAME})
set_tests_properties(sim_closedloop_by_name.paper-2-single-obstacle PROPERTIES
                     LABELS closedloop TIMEOUT 300)

# Negative control of the magnetic-compass tests: the host-sim board without its
# `[sources] variation`, so the simulated GNSS's 127258 is untrusted and the firmware takes
# the World Magnetic Model's variation at the datum instead of the scene's 15 deg. The
# bounds that the magnetic-compass runs meet must then be exceeded.
set(USV_BOARD_NO_VARIATION "${CMAKE_CURRENT_BINARY_DIR}/board-no-variation.toml")
string(REPLACE "variation = [20] " "" _usv_no_var "${_usv_board}")
if(_usv_no_var STREQUAL _usv_board)
  message(FATAL_ERROR "boards/host-sim/board.toml: expected 'variation = [20] ' to make the "
                      "board without a trusted variation source")
endif()
file(WRITE "${USV_BOARD_NO_VARIATION}" "${_usv_no_var}")
add_test(NAME sim_closedloop_untrusted_variation.magnetic-compass-127258
         COMMAND usv_sim_closedloop_test magnetic-compass-127258 ${USV_BOARD_NO_VARIATION}
                 --unlike paper-2-single-obstacle --no-golden)
set_tests_properties(sim_closedloop_untrusted_variation.magnetic-compass-127258 PROPERTIES
                     LABELS closedloop TIMEOUT 300)

# The executable refuses a bad scenario file with exit 2 and a message naming file:line: key.
add_test(NAME sim_cli.bad_scenario
  COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_scenario.sh $<TARGET_FILE:usv-sim>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-fault-kind.toml ${USV_SIM_TEST_OUT}/bad-scenario)
set_tests_properties(sim_cli.bad_scenario PROPERTIES LABELS unit TIMEOUT 60)

# Bad arguments and files refused with the accepted range; a run that misses its goal
# exits 5.
add_test(NAME sim_cli.hostile_args
  COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile_args.sh $<TARGET_FILE:usv-sim>
          ${PROJECT_SOURCE_DIR}/sim_host/scenarios/paper-1-target-point.toml
          ${USV_SIM_TEST_OUT}/hostile-args)
set_tests_properties(sim_cli.hostile_args PROPERTIES LABELS unit TIMEOUT 300)

# Host-in-the-loop: usv-autopilot and usv-sim as two processes over a real vcan, the
# three paper scenarios and every COLREG encounter type; trajectory must equal the loopback
# run's. All of them run in ONE scripts/vcan-run guest (sim_hil_vcan.guest, a fixture:
# where the vcan is a QEMU guest, each boot costs seconds of emulated CPU), one after the
# other; each scenario keeps its own test, sim_hil_vcan.NAME, which prints that scenario's
# output and fails on its result alone. One scenario by hand:
# scripts/vcan-run --rw OUT -- tests/sim_host/hil_vcan.sh SIM AUTOPILOT JUDGE BOARD SCENARIO OUT
if(NOT CMAKE_CROSSCOMPILING AND USV_BUILD_VCAN_TESTS AND TARGET usv-autopilot
   AND EXISTS "${USV_VCAN_RUN}")
  set(out "${USV_SIM_TEST_OUT}/hil")
  file(MAKE_DIRECTORY "${out}")  # --rw needs it to exist before the guest boots
  set(hil_list "")
  set(hil_names "")
  # paper-2 runs with the AHRS trusted by NAME: the claims cross the real vcan between
  # two processes (the simulator's start-up claims, and its answer to the request the
  # autopilot sends from the null address as it starts).
  foreach(name paper-1-target-point paper-2-single-obstacle paper-3-two-obstacles)
    set(board "${PROJECT_SOURCE_DIR}/boards/host-sim/board.toml")
    if(name STREQUAL "paper-2-single-obstacle")
      set(board "${USV_BOARD_BY_NAME}")
    endif()
    string(APPEND hil_list "${name}\t$<TARGET_FILE:usv-sim>\t$<TARGET_FILE:usv-autopilot>\t"
           "$<TARGET_FILE:usv_sim_check_run>\t${board}\t"
           "${PROJECT_SOURCE_DIR}/sim_host/scenarios/${name}.toml\t${out}\n")
    list(APPEND hil_names ${name})
  endforeach()
  # Every encounter type the same way (at 2 m/s), judged by colreg_test's rules (hil_vcan.sh
  # ... colreg): the other vessel reaches the autopilot only as AIS frames on the real vcan.
  foreach(name colreg-head-on colreg-crossing-starboard colreg-crossing-port-stand-on
               colreg-crossing-port-gives-way colreg-overtaking colreg-being-overtaken)
    string(APPEND hil_list "${name}\t$<TARGET_FILE:usv-sim>\t$<TARGET_FILE:usv-autopilot>\t"
           "$<TARGET_FILE:usv_sim_colreg_test>\t${PROJECT_SOURCE_DIR}/boards/host-sim/board.toml\t"
           "${PROJECT_SOURCE_DIR}/sim_host/scenarios/colreg/${name}.toml\t${out}\tcolreg\n")
    list(APPEND hil_names ${name})
  endforeach()
  file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/hil_vcan_scenarios.tsv" CONTENT "${hil_list}")
  add_test(NAME sim_hil_vcan.guest
    COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_vcan.sh --guest ${USV_VCAN_RUN}
            ${CMAKE_CURRENT_BINARY_DIR}/hil_vcan_scenarios.tsv ${out})
  # The guest limit sits below ctest's, so a hung guest reports itself.
  # COST: the longest vcan test, started first when ctest has no timings yet (a clean CI
  # clone), so the short ones fill the other slot around it.
  set_tests_properties(sim_hil_vcan.guest PROPERTIES LABELS vcan TIMEOUT 1800 COST 10000
                       ENVIRONMENT "USV_VCAN_TIMEOUT_S=1740" FIXTURES_SETUP usv_sim_hil_vcan)
  foreach(name IN LISTS hil_names)
    add_test(NAME sim_hil_vcan.${name}
      COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/hil_vcan.sh --result ${out} ${name})
    set_tests_properties(sim_hil_vcan.${name} PROPERTIES LABELS vcan TIMEOUT 60
                         FIXTURES_REQUIRED usv_sim_hil_vcan)
  endforeach()
  usv_release_stage_needs(usv-sim usv-autopilot usv_sim_check_run usv_sim_colreg_test)
endif()
