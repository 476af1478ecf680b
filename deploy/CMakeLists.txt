# deploy/: what an installation needs besides the executables (issue 8): systemd units
# (deploy/systemd/), default configuration for /etc/phm (deploy/config/), Cyclone configs
# (deploy/dds/), scenarios (deploy/scenarios/), the DDS Security tool (deploy/security/), and the
# .deb (cmake/Packaging.cmake). The executables install themselves (install(TARGETS) in their
# folders) into CMAKE_INSTALL_BINDIR.
#
# The units and the configuration are laid out at install time by systemd/InstallUnits.cmake,
# because their paths depend on the prefix of that installation (see the comment there):
#   cmake --install build --prefix /tmp/stage            units in /tmp/stage/lib/systemd/system
#   DESTDIR=/tmp/root cmake --install build --prefix /usr  what the .deb holds, under /tmp/root
#   cd build && cpack -G DEB                             phm_<version>_<arch>.deb

install(PROGRAMS security/phm-security DESTINATION ${CMAKE_INSTALL_BINDIR})

install(CODE "
  set(PHM_DEPLOY_SOURCE_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")
  set(PHM_DOC_SOURCE_DIR \"${PROJECT_SOURCE_DIR}/docs\")
  set(PHM_DEPLOY_WORK_DIR \"${CMAKE_CURRENT_BINARY_DIR}\")
  set(PHM_REL_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(PHM_REL_DATADIR \"${CMAKE_INSTALL_DATADIR}\")
  set(PHM_REL_DOCDIR \"${CMAKE_INSTALL_DOCDIR}\")
  include(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/InstallUnits.cmake\")
")

include(${PROJECT_SOURCE_DIR}/cmake/Packaging.cmake)
