# usv_warnings: the strict warning set every project target links to.
add_library(usv_warnings INTERFACE)
target_compile_options(usv_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(USV_WERROR)
  target_compile_options(usv_warnings INTERFACE -Werror)
endif()
