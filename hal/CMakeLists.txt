# usv_hal_api: the pure interface headers (CanBus, CanFrame, MonotonicClock).
# The HAL helper adds the backends below.
add_library(usv_hal_api INTERFACE)
target_include_directories(usv_hal_api INTERFACE include)
