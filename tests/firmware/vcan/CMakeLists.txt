# The real usv-autopilot against a scripted peer over a real kernel vcan (label vcan).
# Not registered in cross builds (no vcan runner for the target).
add_executable(usv-fw-vcan-peer peer.cpp)
target_link_libraries(usv-fw-vcan-peer PRIVATE usv_fw_config usv_control usv_hal
                                               usv_hal_socketcan usv_nmea2000 usv_warnings)
get_filename_component(USV_FW_SRC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
add_test(NAME firmware.autopilot.vcan
         COMMAND ${USV_VCAN_RUN} -- $<TARGET_FILE:usv-fw-vcan-peer> $<TARGET_FILE:usv-autopilot>
                 ${USV_FW_SRC_ROOT}/boards/host-sim/board.toml
                 ${USV_FW_SRC_ROOT}/boards/host-sim/mission.toml)
set_tests_properties(firmware.autopilot.vcan PROPERTIES
  LABELS vcan TIMEOUT 600 ENVIRONMENT "USV_VCAN_TIMEOUT_S=540")
usv_release_stage_needs(usv-fw-vcan-peer usv-autopilot)
