# InstallUnits.cmake: runs at install time (`cmake --install`, CPack), included by the install
# script that deploy/CMakeLists.txt registers. It lays out what is not an executable: systemd
# units, the sysusers.d entry, the default configuration, the Cyclone configs and the scenarios.
#
# Paths are decided here, from the prefix of this installation, and not at configure time: the units
# name the installed executables by absolute path (ExecStart), and `cmake --install --prefix P` and
# CPack (prefix /usr, DESTDIR = its staging directory) must both get units that point at their
# own binaries.
#   prefix /usr (a .deb) or /:  configuration in /etc/phm, units in /lib/systemd/system (Debian 12)
#   any other prefix P:         configuration in P/etc/phm, units in P/lib/systemd/system
# DESTDIR is honoured by file(INSTALL), which also records every file in install_manifest.txt.
#
# Input variables (set by deploy/CMakeLists.txt): PHM_DEPLOY_SOURCE_DIR (deploy/), PHM_DOC_SOURCE_DIR
# (docs/), PHM_DEPLOY_WORK_DIR (scratch folder in the build tree), PHM_REL_BINDIR, PHM_REL_DATADIR,
# PHM_REL_DOCDIR (GNUInstallDirs paths relative to the prefix).

set(_prefix "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/+$" "" _prefix "${_prefix}")
if(_prefix STREQUAL "/usr" OR _prefix STREQUAL "")
  set(_root_prefix "")
else()
  set(_root_prefix "${_prefix}")
endif()
if(_prefix STREQUAL "")
  set(_prefix "/usr")
endif()

set(PHM_BINDIR "${_prefix}/${PHM_REL_BINDIR}")
set(PHM_DATADIR "${_prefix}/${PHM_REL_DATADIR}/phm")
set(PHM_DOCDIR "${_prefix}/${PHM_REL_DOCDIR}")
set(PHM_SYSCONFDIR "${_root_prefix}/etc/phm")
set(PHM_UNITDIR "${_root_prefix}/lib/systemd/system")
set(PHM_SYSUSERSDIR "${_prefix}/lib/sysusers.d")

file(READ "${PHM_DEPLOY_SOURCE_DIR}/systemd/hardening.inc" PHM_HARDENING)
# Scratch space of this installation (one per DESTDIR and prefix: installs may run concurrently).
string(MD5 _key "$ENV{DESTDIR}|${CMAKE_INSTALL_PREFIX}")
set(_work "${PHM_DEPLOY_WORK_DIR}/install-${_key}")
file(REMOVE_RECURSE "${_work}")
file(MAKE_DIRECTORY "${_work}/units" "${_work}/config/ema-sim")

# The units: @VAR@ placeholders filled in, the shared hardening block pasted in.
file(GLOB _unit_templates "${PHM_DEPLOY_SOURCE_DIR}/systemd/*.service.in" "${PHM_DEPLOY_SOURCE_DIR}/systemd/*.target.in")
set(_units "")
foreach(_t IN LISTS _unit_templates)
  get_filename_component(_name "${_t}" NAME)
  string(REGEX REPLACE "\\.in$" "" _name "${_name}")
  configure_file("${_t}" "${_work}/units/${_name}" @ONLY)
  list(APPEND _units "${_work}/units/${_name}")
endforeach()
file(INSTALL DESTINATION "${PHM_UNITDIR}" TYPE FILE PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
     FILES ${_units})
file(INSTALL DESTINATION "${PHM_SYSUSERSDIR}" TYPE FILE RENAME phm.conf
     FILES "${PHM_DEPLOY_SOURCE_DIR}/systemd/phm.sysusers")

# Default configuration. The shipped files name the .deb's paths; another prefix gets its own.
function(_phm_config_file src dst_dir)
  file(READ "${src}" _text)
  string(REPLACE "/usr/share/phm" "${PHM_DATADIR}" _text "${_text}")
  string(REPLACE "/etc/phm" "${PHM_SYSCONFDIR}" _text "${_text}")
  get_filename_component(_name "${src}" NAME)
  file(WRITE "${dst_dir}/${_name}" "${_text}")
endfunction()
file(GLOB _configs "${PHM_DEPLOY_SOURCE_DIR}/config/*.json" "${PHM_DEPLOY_SOURCE_DIR}/config/*.env")
foreach(_c IN LISTS _configs)
  _phm_config_file("${_c}" "${_work}/config")
endforeach()
file(GLOB _actuators "${PHM_DEPLOY_SOURCE_DIR}/config/ema-sim/*.env")
foreach(_c IN LISTS _actuators)
  _phm_config_file("${_c}" "${_work}/config/ema-sim")
endforeach()
# The Cyclone config of a single-host installation: the loopback one.
configure_file("${PHM_DEPLOY_SOURCE_DIR}/dds/cyclone-loopback.xml" "${_work}/config/cyclone.xml" COPYONLY)
file(INSTALL DESTINATION "${PHM_SYSCONFDIR}" TYPE DIRECTORY
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ FILES "${_work}/config/")

# Shared data: the Cyclone configs (reference copies, and the base phm-security builds on), the
# scenarios, the operator's guide.
file(INSTALL DESTINATION "${PHM_DATADIR}" TYPE DIRECTORY FILES "${PHM_DEPLOY_SOURCE_DIR}/dds"
     "${PHM_DEPLOY_SOURCE_DIR}/scenarios")
file(INSTALL DESTINATION "${PHM_DOCDIR}" TYPE FILE FILES "${PHM_DOC_SOURCE_DIR}/operations.md")
