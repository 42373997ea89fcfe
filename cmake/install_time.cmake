# Runs inside cmake --install (and CPack's install), where CMAKE_INSTALL_PREFIX and
# DESTDIR are those of this install. Set by cmake/install.cmake: QUADTRACK_SOURCE_DIR,
# QUADTRACK_STAGING_DIR, QUADTRACK_CONFIG_DIR, QUADTRACK_SYSTEMD_UNIT_DIR, QUADTRACK_BINDIR.

function(quadtrack_absolute out path)
  if(IS_ABSOLUTE "${path}")
    set(${out} "${path}" PARENT_SCOPE)
  else()
    set(${out} "${CMAKE_INSTALL_PREFIX}/${path}" PARENT_SCOPE)
  endif()
endfunction()

quadtrack_absolute(bindir "${QUADTRACK_BINDIR}")
quadtrack_absolute(unitdir "${QUADTRACK_SYSTEMD_UNIT_DIR}")
# One staging folder per (DESTDIR, prefix): two installs at once do not share files.
string(MD5 staging_key "$ENV{DESTDIR}|${CMAKE_INSTALL_PREFIX}")
set(staging "${QUADTRACK_STAGING_DIR}/${staging_key}")

# The units in systemd/ name /usr/bin/quadtrackd (the package's path): use this install's.
foreach(unit quadtrackd.service quadtrackd@.service)
  file(READ "${QUADTRACK_SOURCE_DIR}/systemd/${unit}" text)
  string(REPLACE "/usr/bin/quadtrackd" "${bindir}/quadtrackd" text "${text}")
  file(WRITE "${staging}/${unit}" "${text}")
  # file(INSTALL) adds DESTDIR itself, as install() does.
  file(INSTALL "${staging}/${unit}" DESTINATION "${unitdir}"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
endforeach()

# The site config: installed once, never overwritten. When an edited one is there
# and the shipped one differs, the shipped one goes beside it as quadtrack.yaml.new
# (the Debian package declares it a conffile: dpkg asks instead).
set(config_dir "${QUADTRACK_CONFIG_DIR}")
set(present_file "$ENV{DESTDIR}${config_dir}/quadtrack.yaml")
set(shipped "${QUADTRACK_SOURCE_DIR}/config/quadtrack.yaml")
if(NOT EXISTS "${present_file}")
  file(INSTALL "${shipped}" DESTINATION "${config_dir}"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
else()
  file(READ "${present_file}" present)
  file(READ "${shipped}" new)
  if(present STREQUAL new)
    message(STATUS "Up-to-date: ${present_file}")
  else()
    message(STATUS "Keeping the edited ${present_file}; the shipped one is quadtrack.yaml.new")
    file(WRITE "${staging}/quadtrack.yaml.new" "${new}")
    file(INSTALL "${staging}/quadtrack.yaml.new" DESTINATION "${config_dir}"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
  endif()
endif()
