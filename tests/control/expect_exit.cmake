# Runs EXE (through EMU when cross-compiling) with ARGS (a ;-list passed as a |-list) and
# fails unless its exit status is CODE and stderr names the problem (and, when WANT is
# given, contains that text).
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${EMU} ${EXE} ${args} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL CODE)
  message(FATAL_ERROR "expected exit ${CODE}, got ${rc}; stderr: ${err}")
endif()
if(NOT err MATCHES "usv-mpc: ")
  message(FATAL_ERROR "no clear message on stderr: '${err}'")
endif()
if(DEFINED WANT)
  string(FIND "${err}" "${WANT}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "stderr lacks '${WANT}': '${err}'")
  endif()
endif()
message(STATUS "exit ${rc}: ${err}")
