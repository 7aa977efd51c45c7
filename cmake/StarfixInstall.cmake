# `cmake --install build --prefix P`: P/bin/starfix, the libraries and their headers, the CMake package
# (P/lib/cmake/starfix: starfixConfig.cmake, its version file and the exported targets starfix::core ...
# starfix::sim), and under P/share/starfix the assets, the plotting scripts and the catalogue when it is built.
include(CMakePackageConfigHelpers)
set(STARFIX_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/starfix)

install(EXPORT starfixTargets NAMESPACE starfix:: DESTINATION ${STARFIX_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/starfixConfig.cmake.in
  ${CMAKE_BINARY_DIR}/starfixConfig.cmake INSTALL_DESTINATION ${STARFIX_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/starfixConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/starfixConfig.cmake ${CMAKE_BINARY_DIR}/starfixConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/StarfixDependencies.cmake DESTINATION ${STARFIX_CMAKE_DIR})

set(STARFIX_SHARE ${CMAKE_INSTALL_DATADIR}/starfix)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${STARFIX_SHARE}/assets)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_nav.py ${PROJECT_SOURCE_DIR}/scripts/plot_tune.py
  DESTINATION ${STARFIX_SHARE}/scripts)
# The imported catalogue, if `make catalog` has built it (a pattern database is rebuilt where it is missing).
install(FILES ${STARFIX_DATA_DIR}/catalog_v8.fits DESTINATION ${STARFIX_SHARE}/data OPTIONAL)
