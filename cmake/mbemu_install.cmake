# Installation (docs/install.md): `cmake --install` in the FHS layout, and CPack's .deb.
#   bin/                      mbemu, mbemud
#   share/mbemu/config/       the presets (sonars/), example configurations, sample SVPs (svp/)
#   share/mbemu/data/         the bundled demo data (terrain, navigation logs, vendor samples)
#   share/doc/mbemu/          README and docs/
#   etc/mbemud/mbemud.yaml    the service's configuration: the demo with absolute data paths into
#                             share/mbemu/ and recordings in var/lib/mbemud/ (/etc and /var/lib
#                             when the prefix is /usr, as GNUInstallDirs does)
#   lib/systemd/system/mbemud.service
# The last two are written at install time (cmake/install_service.cmake), so that they name the
# prefix actually installed to (`cmake --install build --prefix DIR`, CPack's /usr).
include(GNUInstallDirs)

install(TARGETS mbemu mbemud RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mbemu/config
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.csv" PATTERN "*.md")
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mbemu/data)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(CODE "
  set(MBEMU_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(MBEMU_STAGING_DIR \"${PROJECT_BINARY_DIR}/install-service\")
  set(MBEMU_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(MBEMU_DATADIR \"${CMAKE_INSTALL_DATADIR}\")")
install(SCRIPT cmake/install_service.cmake)

# The Debian package: `cpack -G DEB` in the build directory (tests/tools/install_check.sh deb).
# Installed with DESTDIR under /usr, so /etc/mbemud and the unit land where Debian has them.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME mbemu)
set(CPACK_PACKAGE_VENDOR "mbemu")
set(CPACK_PACKAGE_CONTACT "mbemu maintainers <mbemu@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "hardware-in-the-loop multibeam echo sounder emulator (mbemud daemon and mbemu tool)")
set(CPACK_PACKAGE_DESCRIPTION
  "mbemud simulates the pings of a multibeam echo sounder over real terrain, driven by live or\n built-in navigation, and sends KMALL, .all and Teledyne 7k datagrams to acquisition software.")
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Depends: the Debian runtime packages of the libraries the binaries link, from dpkg-shlibdeps.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${PROJECT_SOURCE_DIR}/cmake/debian/conffiles")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
