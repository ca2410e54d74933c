# usv_hal_api: the pure interface headers (CanBus, CanFrame, MonotonicClock, backends'
# declarations). No OS header is reachable from here.
add_library(usv_hal_api INTERFACE)
target_include_directories(usv_hal_api INTERFACE include)

# usv_hal: OS-light pieces (loopback network, POSIX monotonic clock).
add_library(usv_hal STATIC src/loopback_bus.cpp src/posix_clock.cpp)
target_link_libraries(usv_hal PUBLIC usv_hal_api PRIVATE usv_warnings)

# usv_hal_socketcan: the SocketCAN backend (socketcan_bus.cpp, the only code that includes
# <linux/can.h>) and the rtnetlink bit-rate query (can_bitrate.cpp).
add_library(usv_hal_socketcan STATIC src/socketcan_bus.cpp src/can_bitrate.cpp)
target_link_libraries(usv_hal_socketcan PUBLIC usv_hal PRIVATE usv_warnings)

usv_unity_build(usv_hal usv_hal_socketcan)
