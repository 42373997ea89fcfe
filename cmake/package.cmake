# The Debian package: cmake --build build --target package -> build/quadtrack_VERSION-1_ARCH.deb.
# Everything cmake --install puts (cmake/install.cmake), under /usr, /etc and the unit
# directory; /etc/quadtrack/quadtrack.yaml is a conffile; the maintainer scripts in
# cmake/debian/ create the quadtrack system user and group and enable nothing.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME quadtrack)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "quadtrackd flies a Parrot AR.Drone 2.0 from a ground computer: poses from motion\n"
    "capture over VRPN, a nonlinear model predictive controller (CGMRES) with target\n"
    "position control, AT commands over Wi-Fi. With quadtrackctl (the operator's\n"
    "command line), quadtrack-sim (a simulator speaking both protocols),\n"
    "quadtrack-inspect (pcap decoder), quadtrack-tune, quadtrack-identify and\n"
    "quadtrack-plot.")
string(REPLACE ";" "" CPACK_PACKAGE_DESCRIPTION "${CPACK_PACKAGE_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "quadtrack maintainers <quadtrack@localhost>")
# Installed with DESTDIR into the staging root and the prefix /usr, so that the
# install-time steps (cmake/install_time.cmake) see /usr and absolute paths (/etc,
# the unit directory) land in the staging root too.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
# The shared libraries' packages come from dpkg-shlibdeps; these are what it cannot see.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, python3, python3-numpy")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${PROJECT_SOURCE_DIR}/cmake/debian/conffiles;${PROJECT_SOURCE_DIR}/cmake/debian/postinst;${PROJECT_SOURCE_DIR}/cmake/debian/prerm;${PROJECT_SOURCE_DIR}/cmake/debian/postrm")
include(CPack)
