# sim_host/: the vessel simulator (the far side of the bus).
#   usv_sim   plant, servo, environment, sensors, faults, scenarios, metrics, writers and,
#             when the bus/firmware targets exist, the lock-step bus runner
#   usv-sim   the executable: run / sweep
set(USV_SIM_CORE_SOURCES
  src/maneuvering3dof.cpp
  src/plant.cpp
  src/actuator.cpp
  src/scenario.cpp
  src/path.cpp
  src/world.cpp
  src/metrics.cpp
  src/traffic.cpp)

set(USV_SIM_HAVE_BUS OFF)
if(TARGET usv_hal AND TARGET usv_nmea2000 AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/bus_runner.cpp")
  set(USV_SIM_HAVE_BUS ON)
endif()
set(USV_SIM_HAVE_FIRMWARE OFF)
if(USV_SIM_HAVE_BUS AND TARGET usv_firmware)
  set(USV_SIM_HAVE_FIRMWARE ON)
endif()
set(USV_SIM_HAVE_BUS ${USV_SIM_HAVE_BUS} CACHE INTERNAL "usv_sim has the bus runner")
set(USV_SIM_HAVE_FIRMWARE ${USV_SIM_HAVE_FIRMWARE} CACHE INTERNAL "usv_sim links usv_firmware")

add_library(usv_sim STATIC ${USV_SIM_CORE_SOURCES})
target_include_directories(usv_sim PUBLIC include)
# usv_fw_config: the bounded file reader the firmware's own loaders use.
target_link_libraries(usv_sim PUBLIC usv_control PRIVATE usv_tomlpp usv_fw_config usv_warnings)
target_compile_definitions(usv_sim PRIVATE
  USV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(USV_SIM_HAVE_BUS)
  target_sources(usv_sim PRIVATE src/sim_frames.cpp src/bus_runner.cpp src/candump_writer.cpp
                                 src/ais_transponder.cpp)
  target_link_libraries(usv_sim PUBLIC usv_hal usv_nmea2000)
  target_compile_definitions(usv_sim PUBLIC USV_SIM_HAVE_BUS=1)
  if(TARGET usv_hal_socketcan)
    target_link_libraries(usv_sim PUBLIC usv_hal_socketcan)
    target_compile_definitions(usv_sim PUBLIC USV_SIM_HAVE_SOCKETCAN=1)
  endif()
  if(TARGET usv_fw_config)
    target_link_libraries(usv_sim PUBLIC usv_fw_config)
    target_compile_definitions(usv_sim PUBLIC USV_SIM_HAVE_FW_CONFIG=1)
  endif()
endif()
if(USV_SIM_HAVE_FIRMWARE)
  target_sources(usv_sim PRIVATE src/loopback_peer.cpp)
  target_link_libraries(usv_sim PUBLIC usv_firmware)
  target_compile_definitions(usv_sim PUBLIC USV_SIM_HAVE_FIRMWARE=1)
endif()

if(USV_SIM_HAVE_BUS)
  add_executable(usv-sim src/main.cpp)
  target_link_libraries(usv-sim PRIVATE usv_sim usv_fw_config usv_tomlpp usv_warnings)
  target_compile_definitions(usv-sim PRIVATE USV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The board's package is the autopilot's: a cross build makes the simulator for its
  # closed-loop tests only (they run under the emulator), not to install.
  if(NOT CMAKE_CROSSCOMPILING)
    install(TARGETS usv-sim RUNTIME DESTINATION bin)
  endif()
endif()

usv_unity_build(usv_sim)
