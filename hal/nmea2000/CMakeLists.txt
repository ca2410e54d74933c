# usv_nmea2000: the NMEA 2000 message layer shared by the firmware and the simulator.
# Pure codec: no OS calls, no heap, no exceptions. The std::istream candump reader is a
# separate library (usv_nmea2000_io) so the firmware tick never links it by accident.
add_library(usv_nmea2000 STATIC
  src/can_id.cpp
  src/diagnostics.cpp
  src/messages.cpp
  src/fast_packet.cpp
  src/proprietary.cpp
  src/candump_log.cpp
  src/ais.cpp)
target_include_directories(usv_nmea2000 PUBLIC include)
target_link_libraries(usv_nmea2000 PUBLIC usv_hal_api PRIVATE usv_warnings)

add_library(usv_nmea2000_io STATIC src/candump_reader.cpp)
target_link_libraries(usv_nmea2000_io PUBLIC usv_nmea2000 PRIVATE usv_warnings)

usv_unity_build(usv_nmea2000 usv_nmea2000_io)
