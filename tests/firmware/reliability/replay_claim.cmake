# Replays a hostile-input log with the real usv-autopilot and checks that the rudder
# orders come back after another device takes the autopilot's address: after the steal at
# t = 10 s, every replayed tick from t = 12 s on sends a 127245 from our address (35), and
# the displacement and its end are alarms in the log.
#   cmake -DEXE=<usv-autopilot> [-DEMULATOR=...] -DXZ=<xz> -DSRC=<source root> -DWORK=<dir> -DCASE=<name> -P this
if(NOT EXISTS "${EXE}")
  message(FATAL_ERROR "${EXE} is not built (build the usv-autopilot target first)")
endif()
set(data "${SRC}/tests/data/reliability")
set(mission "${SRC}/sim_host/scenarios/paper-2-single-obstacle.toml")
if(CASE STREQUAL "table_full_then_steal")
  # 246 NAMEs fill the claim table at t = 10 s, then a lower NAME claims address 35.
  set(board "${SRC}/boards/host-sim/board.toml")
  set(log claim_table_full_then_steal.log)
  set(expect "cannot claim (no free address)")
elseif(CASE STREQUAL "fixed_address_steal")
  # arbitrary_address_capable = false: one lower-NAME claim for 35 at t = 10 s.
  set(board "${data}/board_not_aac.toml")
  set(log claim_steal_only.log)
  set(expect "cannot claim (fixed address)")
else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/out")
execute_process(COMMAND "${XZ}" -dc "${data}/${log}.xz" OUTPUT_FILE "${WORK}/${log}"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "xz -dc ${data}/${log}.xz failed: ${rc}")
endif()
execute_process(COMMAND ${EMULATOR} "${EXE}" --board "${board}" --mission "${mission}"
                        --replay "${WORK}/${log}" --out "${WORK}/out"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
file(WRITE "${WORK}/stderr.txt" "${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "usv-autopilot --replay exited ${rc}:\n${err}")
endif()
set(t_back 12.0)
# Ticks replayed after t_back (ticks.csv, first column t_s) ...
file(STRINGS "${WORK}/out/ticks.csv" rows REGEX "^[0-9]")
set(ticks 0)
foreach(r ${rows})
  string(REGEX MATCH "^[0-9.]+" t "${r}")
  if(t GREATER t_back)
    math(EXPR ticks "${ticks} + 1")
  endif()
endforeach()
# ... and the rudder orders (127245, priority 2, from 35) sent after it.
file(STRINGS "${WORK}/out/commands.log" orders REGEX "^\\([0-9.]+\\) [^ ]+ 09F10D23#")
set(after 0)
set(before 0)
foreach(o ${orders})
  string(REGEX MATCH "^\\(([0-9.]+)\\)" m "${o}")
  if(CMAKE_MATCH_1 GREATER t_back)
    math(EXPR after "${after} + 1")
  else()
    math(EXPR before "${before} + 1")
  endif()
endforeach()
message(STATUS "${CASE}: ${before} orders up to t = ${t_back} s, ${after} after it, in ${ticks} ticks")
if(ticks LESS 600)
  message(FATAL_ERROR "only ${ticks} ticks after t = ${t_back} s: not the expected log")
endif()
if(NOT after EQUAL ticks)
  message(FATAL_ERROR "${after} rudder orders from address 35 in the ${ticks} ticks after "
                      "t = ${t_back} s: steering did not resume")
endif()

foreach(e "${expect}" "alarm address-displaced RAISED" "alarm address-cannot-claim RAISED"
          "address 35 free after the request for claims: claiming it"
          "alarm address-cannot-claim cleared" "alarm address-displaced cleared")
  string(FIND "${err}" "${e}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "not in the log: \"${e}\"\n${err}")
  endif()
endforeach()
