# cpack: an arm64 (or host) .deb with the autopilot, its systemd unit and board files,
# shaped as Debian's checker (lintian, run by the aarch64 stage of scripts/test.sh) wants
# it: stripped binaries, a manual page per program, changelog.Debian.gz and a
# machine-readable copyright file in /usr/share/doc/usv-autopilot, maintainer scripts
# through deb-systemd-helper (boards/debian/). Targets add themselves to install().
#
# Maintainer: the copyright holder named in LICENSE, at the address the project's commits
# are made with (a no-reply address: the project has no mailing list). Whoever ships the
# package to boats sets their own: -DUSV_DEB_MAINTAINER="Name <address>".
set(USV_DEB_MAINTAINER
    "usv-autopilot contributors <maintainers@users.noreply.usvautopilot.example>"
    CACHE STRING "Maintainer field of the .deb")
set(USV_DEB_DIR "${PROJECT_SOURCE_DIR}/boards/debian")
set(USV_DOC_DIR "share/doc/usv-autopilot")

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "usv-autopilot")
set(CPACK_PACKAGE_VENDOR "usv-autopilot contributors")
set(CPACK_PACKAGE_CONTACT "${USV_DEB_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "risk-augmented MPC autopilot for small unmanned surface vessels")
# The extended description (lintian: extended-description-is-empty without it).
set(CPACK_PACKAGE_DESCRIPTION
"Track-keeping autopilot for a small unmanned surface vessel on an NMEA 2000
bus (SocketCAN). A model-predictive controller on a Nomoto and Serret-Frenet
model, with a risk state for nearby obstacles, turns position, heading and
obstacle reports into rudder commands every 80 ms; failsafes hold or centre
the rudder when sensors go stale.

The package holds usv-autopilot with its systemd unit (not enabled on
installation), the SL-20Y board file and a sample mission under
/etc/usv-autopilot, and usv-mpc, which prints one MPC solve or the model
analysis as JSON.")
# Debian revision 1 of upstream PROJECT_VERSION; boards/debian/changelog must agree.
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "misc")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "arm64")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1 (>= 3.0)")
# The maintainer scripts call deb-systemd-helper / deb-systemd-invoke.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${CPACK_DEBIAN_PACKAGE_DEPENDS}, init-system-helpers (>= 1.54~)")
# Installed programs are stripped with the target's strip (aarch64-linux-gnu-strip in the
# cross build: CMake derives CMAKE_STRIP from the compiler's prefix).
set(CPACK_STRIP_FILES TRUE)

# changelog.Debian.gz and copyright. gzip -n: no name or time stamp, a reproducible file.
file(STRINGS "${USV_DEB_DIR}/changelog" usv_changelog_head LIMIT_COUNT 1)
set(usv_deb_version "${PROJECT_VERSION}-${CPACK_DEBIAN_PACKAGE_RELEASE}")
if(NOT usv_changelog_head MATCHES "^usv-autopilot \\(${usv_deb_version}\\) ")
  message(FATAL_ERROR "boards/debian/changelog starts with '${usv_changelog_head}': "
                      "add an entry for ${usv_deb_version} (the package's version)")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${USV_DEB_DIR}/changelog")
execute_process(COMMAND gzip -9n -c "${USV_DEB_DIR}/changelog"
                OUTPUT_FILE "${CMAKE_BINARY_DIR}/changelog.Debian.gz"
                RESULT_VARIABLE usv_gzip_rc)
if(NOT usv_gzip_rc EQUAL 0)
  message(FATAL_ERROR "gzip of boards/debian/changelog failed")
endif()
install(FILES "${CMAKE_BINARY_DIR}/changelog.Debian.gz" "${USV_DEB_DIR}/copyright"
        DESTINATION "${USV_DOC_DIR}")
# The one lintian tag that does not apply (the file says why).
install(FILES "${USV_DEB_DIR}/lintian-overrides" DESTINATION share/lintian/overrides
        RENAME usv-autopilot)

# Manual pages, generated from each program's --help by help2man (section 1: both are in
# /usr/bin). A cross build runs the program under its emulator through a wrapper named
# like the program, so the page's NAME is right.
find_program(USV_HELP2MAN help2man)
set(usv_man_programs)
if(TARGET usv-autopilot)
  list(APPEND usv_man_programs usv-autopilot)
  set(usv_man_name_usv-autopilot "autopilot for small unmanned surface vessels (NMEA 2000, MPC)")
endif()
if(TARGET usv-sim AND NOT CMAKE_CROSSCOMPILING)  # not installed by a cross build
  list(APPEND usv_man_programs usv-sim)
  set(usv_man_name_usv-sim "vessel simulator for usv-autopilot: scenarios in process or over a CAN bus")
endif()
if(TARGET usv-mpc)
  list(APPEND usv_man_programs usv-mpc)
  set(usv_man_name_usv-mpc "one MPC solve or the model analysis of usv-autopilot's controller, as JSON")
endif()
if(USV_SANITIZE)
  # A sanitizer build is never packaged (and its programs' exit may carry leak reports).
  set(usv_man_programs)
endif()
if(usv_man_programs AND NOT USV_HELP2MAN)
  message(STATUS "help2man not found: no manual pages (scripts/install-deps.sh installs it)")
elseif(usv_man_programs)
  set(usv_man_dir "${CMAKE_BINARY_DIR}/man")
  set(usv_man_pages)
  foreach(prog ${usv_man_programs})
    set(wrapper "${usv_man_dir}/bin/${prog}")
    string(JOIN " " emulator ${CMAKE_CROSSCOMPILING_EMULATOR})
    file(GENERATE OUTPUT "${wrapper}"
         CONTENT "#!/bin/sh\nexec ${emulator} \"$<TARGET_FILE:${prog}>\" \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                          WORLD_READ WORLD_EXECUTE)
    set(page "${usv_man_dir}/${prog}.1.gz")
    add_custom_command(
      OUTPUT "${page}"
      COMMAND "${USV_HELP2MAN}" --no-info --section=1 --name=${usv_man_name_${prog}}
              --version-string=${PROJECT_VERSION} --output=${usv_man_dir}/${prog}.1
              "${wrapper}"
      COMMAND gzip -9nf "${usv_man_dir}/${prog}.1"
      DEPENDS ${prog}
      COMMENT "help2man ${prog}"
      VERBATIM)
    list(APPEND usv_man_pages "${page}")
  endforeach()
  add_custom_target(usv-manpages ALL DEPENDS ${usv_man_pages})
  install(FILES ${usv_man_pages} DESTINATION share/man/man1)
endif()

include(CPack)
