# Packaging.cmake: the .deb (CPack, DEB generator), included from deploy/CMakeLists.txt.
#
#   cmake -S . -B build && cmake --build build && (cd build && cpack -G DEB)
#
# The package installs with prefix /usr: executables in /usr/bin, units in /lib/systemd/system,
# configuration in /etc/phm (dpkg conffiles: an upgrade keeps the operator's edits), shared data
# in /usr/share/phm. CPACK_SET_DESTDIR makes CPack install with CMAKE_INSTALL_PREFIX=/usr under a
# DESTDIR, so the install-time layout (deploy/systemd/InstallUnits.cmake) is the one a .deb needs.
# State (/var/lib/phm, StateDirectory= of the units) is not in the package: upgrades and removal
# leave it alone.

set(PHM_PACKAGE_MAINTAINER "phm maintainers <phm@localhost>" CACHE STRING "Maintainer field of the .deb")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME phm)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "phm")
set(CPACK_PACKAGE_CONTACT "${PHM_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)       # with CPACK_SET_DESTDIR, the prefix CPack installs with
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES ON)   # no debug info in the .deb (a -dbgsym package is not made)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)   # phm_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${PHM_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Long description (CPack puts CPACK_PACKAGE_DESCRIPTION_SUMMARY on the first line and indents these).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
"A distributed prognostics and health management system for flight-control
electro-mechanical actuators over Cyclone DDS: simulated actuators and the test
sequencer, the feature, anomaly and prognostics services as systemd units
(phm.target), the operator's watcher phm-watch, the fleet dashboard phm-dashboard
(a web page, a JSON API and Prometheus metrics), phm-probe, and phm-security,
which makes DDS Security credentials (CA, identities, governance, permissions).")
# Shared libraries from dpkg-shlibdeps; the DDS Security plugins are loaded at run time from
# libddsc0debian, so it is named as well; openssl makes the credentials, systemd runs the units;
# phm-dashboard serves Chart.js from libjs-chart.js (read at start, not linked).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libddsc0debian (>= 0.10), systemd, libjs-chart.js")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "openssl")

# Maintainer scripts and the conffiles list.
file(GLOB _phm_conf_sources CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/deploy/config
     ${PROJECT_SOURCE_DIR}/deploy/config/*.json ${PROJECT_SOURCE_DIR}/deploy/config/*.env
     ${PROJECT_SOURCE_DIR}/deploy/config/ema-sim/*.env)
set(_phm_conffiles "/etc/phm/cyclone.xml\n")
foreach(_f IN LISTS _phm_conf_sources)
  string(APPEND _phm_conffiles "/etc/phm/${_f}\n")
endforeach()
file(WRITE ${PROJECT_BINARY_DIR}/debian/conffiles "${_phm_conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_BINARY_DIR}/debian/conffiles
    ${CMAKE_CURRENT_LIST_DIR}/debian/postinst
    ${CMAKE_CURRENT_LIST_DIR}/debian/prerm
    ${CMAKE_CURRENT_LIST_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)
