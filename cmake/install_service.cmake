# Install-time part of cmake/mbemu_install.cmake: writes etc/mbemud/mbemud.yaml (the demo
# configuration with its paths made absolute for the prefix installed to) and the systemd unit.
# Runs with CMAKE_INSTALL_PREFIX as installed to; MBEMU_SOURCE_DIR, MBEMU_STAGING_DIR,
# MBEMU_BINDIR and MBEMU_DATADIR come from the install(CODE) before it. DESTDIR is honoured by
# file(INSTALL).
set(prefix "${CMAKE_INSTALL_PREFIX}")
# GNUInstallDirs' rule: under /usr the configuration is in /etc and the state in /var.
if(prefix STREQUAL "/usr")
  set(etc_dir "/etc")
  set(var_dir "/var")
else()
  set(etc_dir "${prefix}/etc")
  set(var_dir "${prefix}/var")
endif()
set(share_dir "${prefix}/${MBEMU_DATADIR}/mbemu")
set(state_dir "${var_dir}/lib/mbemud")
set(MBEMU_BIN_DIR "${prefix}/${MBEMU_BINDIR}")
set(MBEMU_DOC_DIR "${prefix}/${MBEMU_DATADIR}/doc/mbemu")
set(MBEMU_CONFIG_FILE "${etc_dir}/mbemud/mbemud.yaml")

# The demo configuration, its relative paths (relative to config/) made absolute: data into
# share/mbemu/, recordings and the profile drop file (../out) into var/lib/mbemud.
file(READ "${MBEMU_SOURCE_DIR}/config/mbemud-demo.yaml" yaml)
string(REGEX REPLACE "^(#[^\n]*\n)+" "" yaml "${yaml}")
string(REPLACE ": ../out" ": ${state_dir}" yaml "${yaml}")
string(REPLACE ": ../data/" ": ${share_dir}/data/" yaml "${yaml}")
string(REGEX REPLACE "((simulation_file|profile_file|preset_file|file): )([A-Za-z0-9_][^ \n#]*)"
  "\\1${share_dir}/config/\\3" yaml "${yaml}")
if(yaml MATCHES ": \\.\\./")
  message(FATAL_ERROR "config/mbemud-demo.yaml has a relative path install_service.cmake does "
    "not map; add it there")
endif()
set(header "# mbemud as a service: the demo configuration (config/mbemud-demo.yaml) installed with
# its paths into ${share_dir}, recordings in ${state_dir}.
# An EM 2040 over the bundled NAVO JD211 survey, built-in navigation, KMALL over UDP to
# 127.0.0.1:6020, 7k on 127.0.0.1:7000, Modbus on 127.0.0.1:1502, K-Controller on 14002.
# Schema: ${share_dir}/config/schema.md. Relative paths are relative to
# this file's directory. After editing: systemctl reload mbemud (or restart, docs/install.md).
")
file(MAKE_DIRECTORY "${MBEMU_STAGING_DIR}")
file(WRITE "${MBEMU_STAGING_DIR}/mbemud.yaml" "${header}${yaml}")
configure_file("${MBEMU_SOURCE_DIR}/config/mbemud.service.in"
  "${MBEMU_STAGING_DIR}/mbemud.service" @ONLY)

file(INSTALL DESTINATION "${etc_dir}/mbemud" TYPE FILE FILES "${MBEMU_STAGING_DIR}/mbemud.yaml")
file(INSTALL DESTINATION "${prefix}/lib/systemd/system" TYPE FILE
  FILES "${MBEMU_STAGING_DIR}/mbemud.service")
