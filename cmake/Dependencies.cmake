# Third-party dependencies, all from Debian packages (see scripts/install-deps.sh).
#
# Header-only libraries are re-exported through a staged include folder so a cross
# build never gets -I/usr/include (which would mix the host's C library headers
# into an aarch64 or arm-none-eabi compile).
set(USV_STAGED_INCLUDE "${CMAKE_BINARY_DIR}/staged-include")
file(MAKE_DIRECTORY "${USV_STAGED_INCLUDE}")

function(usv_stage_header_dir name src)
  if(NOT EXISTS "${USV_STAGED_INCLUDE}/${name}")
    file(CREATE_LINK "${src}" "${USV_STAGED_INCLUDE}/${name}" SYMBOLIC)
  endif()
endfunction()

# Eigen 3.4 (libeigen3-dev)
find_path(USV_EIGEN_DIR Eigen/Core PATHS /usr/include/eigen3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
usv_stage_header_dir(Eigen "${USV_EIGEN_DIR}/Eigen")
add_library(usv_eigen INTERFACE)
target_include_directories(usv_eigen SYSTEM INTERFACE "${USV_STAGED_INCLUDE}")
# No Eigen debug-only heap checks leak into the firmware: fixed-size types only.
target_compile_definitions(usv_eigen INTERFACE EIGEN_MPL2_ONLY)

# toml++ 3.3 (libtomlplusplus-dev), used header-only with exceptions disabled so
# parse errors come back as values (the Debian CMake config would link the .so).
find_path(USV_TOMLPP_DIR toml++/toml.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH)
add_library(usv_tomlpp INTERFACE)
if(USV_TOMLPP_DIR)
  usv_stage_header_dir(toml++ "${USV_TOMLPP_DIR}/toml++")
  target_include_directories(usv_tomlpp SYSTEM INTERFACE "${USV_STAGED_INCLUDE}")
  target_compile_definitions(usv_tomlpp INTERFACE TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=0)
  # toml++ 3.3 asserts (Debug: abort) or assumes (clang Release: UB) on some malformed
  # table headers instead of returning a parse error (upstream PR #301). Every TU that
  # parses TOML gets the same no-op assert, and NDEBUG is lifted there so the header never
  # turns the precondition into __builtin_assume. Config files must never crash the boat.
  # (function-style macros cannot go through target_compile_definitions)
  target_compile_options(usv_tomlpp INTERFACE "-DTOML_ASSERT(expr)=static_assert(true)")
  target_compile_options(usv_tomlpp INTERFACE -UNDEBUG)
else()
  message(WARNING "toml++ not found: run scripts/install-deps.sh")
endif()

if(USV_BUILD_TESTS)
  if(CMAKE_CROSSCOMPILING)
    # Debian ships GoogleTest's source; build it with the cross compiler.
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest "${CMAKE_BINARY_DIR}/googletest" EXCLUDE_FROM_ALL SYSTEM)
    # googletest's own CMake already provides the GTest:: aliases.
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)
endif()

if(USV_BUILD_BENCH AND NOT CMAKE_CROSSCOMPILING)
  find_package(benchmark REQUIRED)
endif()

find_package(Threads REQUIRED)
