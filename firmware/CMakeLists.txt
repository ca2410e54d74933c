# firmware/: the autopilot.
#   usv_fw_config   board.toml / mission.toml parsing (firmware/config, fwconfig helper)
#   usv_fw_core     pure loop logic: CLI, modes, failsafes/alarms, sensor freshness,
#                   tick scheduler, diagnostics, telemetry lines (no OS, no heap)
#   usv_firmware    Autopilot (one run_tick per 0.08 s) + the real-time / lock-step /
#                   replay runners; links control, hal, nmea2000, config
#   usv-autopilot   the executable (firmware/src/main.cpp owns every object)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/config/CMakeLists.txt")
  add_subdirectory(config)
endif()

file(GLOB USV_FW_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
if(NOT USV_FW_CORE_SOURCES)
  return()
endif()
add_library(usv_fw_core STATIC ${USV_FW_CORE_SOURCES})
target_include_directories(usv_fw_core PUBLIC include)
target_link_libraries(usv_fw_core PUBLIC usv_hal_api usv_control PRIVATE usv_warnings)
usv_unity_build(usv_fw_core)

set(USV_FW_DEPS usv_control usv_hal usv_nmea2000 usv_fw_config)
set(USV_FW_DEPS_OK ON)
foreach(dep ${USV_FW_DEPS})
  if(NOT TARGET ${dep})
    set(USV_FW_DEPS_OK OFF)
    message(STATUS "firmware: ${dep} not available yet; usv_firmware and usv-autopilot skipped")
  endif()
endforeach()
if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/autopilot.cpp")
  set(USV_FW_DEPS_OK OFF)
endif()

if(USV_FW_DEPS_OK)
  file(GLOB USV_FIRMWARE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
  list(REMOVE_ITEM USV_FIRMWARE_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/src/platform_linux.cpp")
  add_library(usv_firmware STATIC ${USV_FIRMWARE_SOURCES})
  target_include_directories(usv_firmware PUBLIC include)
  target_link_libraries(usv_firmware
    PUBLIC usv_fw_core usv_control usv_hal usv_nmea2000 usv_fw_config
    # usv_nmea2000_io: the candump line reader, for the replay (host-only) alone.
    PRIVATE usv_nmea2000_io usv_warnings)
  # The software version 126996 states.
  target_compile_definitions(usv_firmware PRIVATE USV_VERSION="${PROJECT_VERSION}")
  # Its 30 sources share the stage headers (cmake/Pch.cmake says why).
  target_precompile_headers(usv_firmware PRIVATE <algorithm> <array> <cmath> <cstdint>
                            <cstdio> <cstring> <string> <usv/fw/runners.hpp>
                            <usv/fw/replay.hpp>)
  # steering.cpp instantiates the track controllers: code generation, which a batch does
  # not shorten (cmake/Unity.cmake).
  usv_unity_build(usv_firmware ALONE src/steering.cpp)

  add_executable(usv-autopilot src/main.cpp src/platform_linux.cpp)
  target_link_libraries(usv-autopilot PRIVATE usv_firmware usv_hal_socketcan usv_warnings
                                              Threads::Threads)
  target_compile_definitions(usv-autopilot PRIVATE
    USV_VERSION="${PROJECT_VERSION}")
  install(TARGETS usv-autopilot RUNTIME DESTINATION bin)
  usv_unity_build(usv-autopilot)
endif()
