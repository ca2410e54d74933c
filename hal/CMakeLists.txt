add_library(usv_hal INTERFACE)
target_include_directories(usv_hal INTERFACE include)
