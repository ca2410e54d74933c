# cpack: an arm64 (or host) .deb with the autopilot, its systemd unit and board files.
# Targets add themselves to install(); this file only sets the package metadata.
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "usv-autopilot")
set(CPACK_PACKAGE_VENDOR "usv-autopilot project")
set(CPACK_PACKAGE_CONTACT "usv-autopilot maintainers <maintainers@invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Risk-augmented MPC autopilot for small unmanned surface vessels")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "misc")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "arm64")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.36), libstdc++6 (>= 12)")
include(CPack)
