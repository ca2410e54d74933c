# Runs the real usv-autopilot on a deliberately broken board or mission file and checks
# that it refuses to start (plus one control case with the good files): non-zero exit, the file, key and accepted range on stderr, and
# no attempt to open the CAN interface (so no frame can have been sent).
#   cmake -DEXE=... [-DEMULATOR=...] -DSRC=<source root> -DWORK=<dir> -DCASE=<name> -P this
if(NOT EXISTS "${EXE}")
  message(FATAL_ERROR "${EXE} is not built (build the usv-autopilot target first)")
endif()
file(MAKE_DIRECTORY "${WORK}")
file(READ "${SRC}/boards/host-sim/board.toml" board)
file(READ "${SRC}/boards/host-sim/mission.toml" mission)
# An interface that cannot exist: reaching the bus would print "cannot open CAN interface".
string(REPLACE "interface = \"vcan0\"" "interface = \"usvnone0\"" board "${board}")

set(board_path "${WORK}/board.toml")
set(mission_path "${WORK}/mission.toml")
if(CASE STREQUAL "board_range")
  string(REPLACE "K = 0.6463" "K = 0.0" board "${board}")
  set(expect "invalid board file" "board.toml:" "vessel.K: out of range: 0"
             "greater than 0 and at most 10 1/s")
elseif(CASE STREQUAL "board_missing")
  string(REGEX REPLACE "\nT = 1.0674[^\n]*" "" board "${board}")
  set(expect "invalid board file" "vessel.T: missing required key" "greater than 0 and at most 100 s")
elseif(CASE STREQUAL "mission_range")
  string(APPEND mission "\n[controller]\nNp = 30\nNc = 10\n")
  set(expect "invalid mission file" "mission.toml:" "controller.Np"
             "accepted (Np, Nc) pairs: (10, 10), (20, 20), (60, 10), (80, 10)")
elseif(CASE STREQUAL "mission_unknown")
  string(PREPEND mission "colour = \"red\"\n")
  set(expect "invalid mission file" "mission.toml:1: colour: unknown key" "accepted at top level")
elseif(CASE STREQUAL "mission_unstable")
  # Valid keys one by one, an unstable closed loop together: --check names both files and
  # the keys the controller is built from.
  string(APPEND mission "\n[controller]\nR = 1e6\n")
  set(extra --check)
  set(expect "check failed: " "mission.toml: controller.Np, Nc, Q, R, H, K, T"
             "board.toml: vessel.K, vessel.T" "closed loop not stable")
elseif(CASE STREQUAL "good_files")
  # Control case: the shipped host-sim files pass, so the run gets as far as the bus.
  set(expect "cannot open CAN interface usvnone0")
elseif(CASE STREQUAL "missing_file")
  set(board_path "${WORK}/does-not-exist.toml")
  set(expect "invalid board file" "does-not-exist.toml: cannot open: No such file or directory")
elseif(CASE STREQUAL "board_not_a_file")
  # Read bounded: a device is refused before it is read (it would grow without end).
  set(board_path "/dev/zero")
  set(expect "invalid board file" "/dev/zero: is a character device (a board file must be a regular file)")
elseif(CASE STREQUAL "board_directory")
  set(board_path "${WORK}")
  set(expect "invalid board file" ": is a directory (a board file must be a regular file)")
else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
file(WRITE "${WORK}/board.toml" "${board}")
file(WRITE "${WORK}/mission.toml" "${mission}")

set(cmd ${EMULATOR} "${EXE}" --board "${board_path}" --mission "${mission_path}" ${extra})
execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 30)
message(STATUS "exit ${rc}; stderr:\n${err}")
if(rc EQUAL 0 OR NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "${CASE}: expected a non-zero exit status, got '${rc}'")
endif()
string(FIND "${err}" "invalid" pos)
if(CASE STREQUAL "good_files" AND NOT pos EQUAL -1)
  message(FATAL_ERROR "good_files: the shipped host-sim files were rejected")
endif()
foreach(text IN LISTS expect)
  string(FIND "${err}" "${text}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "${CASE}: stderr lacks \"${text}\"")
  endif()
endforeach()
string(FIND "${err}" "CAN interface" pos)
if(NOT CASE STREQUAL "good_files" AND NOT pos EQUAL -1)
  message(FATAL_ERROR "${CASE}: the autopilot reached the CAN interface with a bad file")
endif()
