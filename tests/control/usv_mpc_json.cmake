# Runs EXE (through EMU when cross-compiling) with ARGS (a |-list) and checks that stdout is
# valid JSON (CMake's parser is strict: nan and inf are not JSON), that the exit status is
# CODE, the top-level "status" is STATUS and, when NULL_KEY is given, that key is null
# and listed in "non_finite".
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${EMU} ${EXE} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL CODE)
  message(FATAL_ERROR "expected exit ${CODE}, got ${rc}; stderr: ${err}")
endif()
string(JSON status ERROR_VARIABLE jerr GET "${out}" status)
if(jerr)
  message(FATAL_ERROR "stdout is not valid JSON (${jerr}):\n${out}")
endif()
if(NOT status STREQUAL STATUS)
  message(FATAL_ERROR "status \"${status}\", expected \"${STATUS}\"")
endif()
if(NULL_KEY)
  string(JSON t TYPE "${out}" ${NULL_KEY})
  if(NOT t STREQUAL "NULL")
    message(FATAL_ERROR "${NULL_KEY} is ${t}, expected null")
  endif()
  string(JSON nf GET "${out}" non_finite)
  if(NOT nf MATCHES "\"${NULL_KEY}\"")
    message(FATAL_ERROR "non_finite lacks ${NULL_KEY}: ${nf}")
  endif()
endif()
message(STATUS "exit ${rc}, status ${status}")
