# The address-claim reproductions of tests/data/reliability (see its README.md, "Address claim"),
# replayed by the real usv-autopilot: the rudder orders resume after the address is stolen.
get_filename_component(_claim_src "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
find_program(USV_XZ NAMES xz)
foreach(case table_full_then_steal fixed_address_steal)
  if(USV_XZ AND TARGET usv-autopilot)
    add_test(NAME fw_reliability_claim_${case}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:usv-autopilot>
                     "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DXZ=${USV_XZ}
                     -DSRC=${_claim_src} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/claim_${case}
                     -DCASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_claim.cmake)
    set_tests_properties(fw_reliability_claim_${case} PROPERTIES LABELS unit TIMEOUT 120)
  else()
    add_test(NAME fw_reliability_claim_${case}
             COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: xz or usv-autopilot not available")
    set_tests_properties(fw_reliability_claim_${case} PROPERTIES LABELS unit
                                                                SKIP_REGULAR_EXPRESSION "SKIPPED")
  endif()
endforeach()
