# cmake --install: the programs in bin/, the site config in /etc/quadtrack/ (never
# overwriting an edited one), the systemd units where pkg-config's systemd.pc says,
# the presets in share/quadtrack/config/, the documentation in share/doc/quadtrack/.
# The Debian package (cmake/package.cmake) installs the same files under /usr.
include(GNUInstallDirs)

# quadtrackd reads /etc/quadtrack/quadtrack.yaml unless told otherwise, whatever the prefix.
set(QUADTRACK_CONFIG_DIR "/etc/quadtrack" CACHE PATH "Where the site config is installed")
pkg_get_variable(QUADTRACK_PC_UNIT_DIR systemd systemdsystemunitdir)
if(NOT QUADTRACK_PC_UNIT_DIR)
  set(QUADTRACK_PC_UNIT_DIR "${CMAKE_INSTALL_LIBDIR}/systemd/system")  # relative: under the prefix
endif()
set(QUADTRACK_SYSTEMD_UNIT_DIR "${QUADTRACK_PC_UNIT_DIR}" CACHE PATH
    "Where the systemd units are installed (default: pkg-config systemd --variable=systemdsystemunitdir)")

set(quadtrack_programs quadtrackd quadtrackctl quadtrack-sim quadtrack-inspect quadtrack-replay
                       quadtrack-bench)
foreach(program IN LISTS quadtrack_programs)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
install(PROGRAMS tools/quadtrack-tune DESTINATION ${CMAKE_INSTALL_BINDIR})
# Its child processes (tools/lib/quadtrack_process.py), where it looks: ../share/quadtrack/python.
install(FILES tools/lib/quadtrack_process.py DESTINATION ${CMAKE_INSTALL_DATADIR}/quadtrack/python)
install(PROGRAMS tools/quadtrack-identify DESTINATION ${CMAKE_INSTALL_BINDIR})
# tools/plot_flight.py, under a command's name.
install(PROGRAMS tools/plot_flight.py DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME quadtrack-plot)

# The documented defaults and the presets (quadtrack-sim run --config .../square-tpc.yaml).
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/quadtrack/config
        FILES_MATCHING PATTERN "*.yaml")
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES systemd/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME systemd.md)

# The units name the program by its installed path, and the site config must
# survive a reinstall: both need the prefix and DESTDIR of the install itself
# (cmake --install --prefix, CPack's /usr), so they are done at install time.
install(CODE "
  set(QUADTRACK_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(QUADTRACK_STAGING_DIR \"${PROJECT_BINARY_DIR}/install-staging\")
  set(QUADTRACK_CONFIG_DIR \"${QUADTRACK_CONFIG_DIR}\")
  set(QUADTRACK_SYSTEMD_UNIT_DIR \"${QUADTRACK_SYSTEMD_UNIT_DIR}\")
  set(QUADTRACK_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  include(\"${PROJECT_SOURCE_DIR}/cmake/install_time.cmake\")
")
