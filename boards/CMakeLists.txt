# Board data and its installation (the root CMakeLists.txt adds this directory; the
# package metadata lives in cmake/Packaging.cmake).
#
#   /etc/usv-autopilot/board.toml, mission.toml   SL-20Y board file and sample mission
#                                                  (dpkg conffiles: kept on upgrade)
#   /lib/systemd/system/usv-autopilot.service      the unit
#   /usr/share/usv-autopilot/boards/<board>/       pristine copies of every board's files
#
# The /etc and /lib destinations are absolute (that is where Debian wants them whatever
# the prefix): `cpack` stages them correctly; a plain `cmake --install` needs DESTDIR or
# root.
set(USV_ETC_DIR "/etc/usv-autopilot" CACHE PATH "Where the board and mission files go")
set(USV_SYSTEMD_UNIT_DIR "/lib/systemd/system" CACHE PATH "Where the systemd unit goes")

install(FILES sl20y/board.toml sl20y/mission.toml
        DESTINATION "${USV_ETC_DIR}")
install(FILES sl20y/usv-autopilot.service
        DESTINATION "${USV_SYSTEMD_UNIT_DIR}")
foreach(board sl20y host-sim)
  install(FILES ${board}/board.toml ${board}/mission.toml
          DESTINATION share/usv-autopilot/boards/${board})
endforeach()
install(FILES sl20y/usv-autopilot.service
        DESTINATION share/usv-autopilot/boards/sl20y)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/../docs/configuration.md")
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/../docs/configuration.md"
          DESTINATION share/doc/usv-autopilot)
endif()

# dpkg must treat the files under /etc as conffiles (a local edit survives an upgrade);
# CPack does not mark them by itself, so list them in the control archive.
set(USV_CONFFILES "${CMAKE_CURRENT_BINARY_DIR}/conffiles")
file(WRITE "${USV_CONFFILES}" "${USV_ETC_DIR}/board.toml\n${USV_ETC_DIR}/mission.toml\n")
# Maintainer scripts, as debhelper's dh_installsystemd would generate them (through
# deb-systemd-helper / deb-systemd-invoke): daemon-reload on install and removal, stop on
# removal, restart a running service on upgrade; the service is never enabled behind the
# user's back, and an administrator's enable is remembered until purge.
list(APPEND CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${USV_CONFFILES}"
     "${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst" "${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm"
     "${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA}" PARENT_SCOPE)
# 0755 scripts and 0644 conffiles regardless of the checkout's umask.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE PARENT_SCOPE)
