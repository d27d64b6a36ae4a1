# Install rules and the CMake package: find_package(mrfluid CONFIG REQUIRED) -> mrfluid::mrfluid.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/mrfluid DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS mrfluid EXPORT mrfluidTargets)
install(EXPORT mrfluidTargets
  NAMESPACE mrfluid::
  DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mrfluid)

configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/mrfluidConfig.cmake.in
  ${PROJECT_BINARY_DIR}/mrfluidConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mrfluid)
# Header-only: the version check must not depend on the consumer's pointer size.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/mrfluidConfigVersion.cmake
  COMPATIBILITY SameMinorVersion
  ARCH_INDEPENDENT)
install(FILES
  ${PROJECT_BINARY_DIR}/mrfluidConfig.cmake
  ${PROJECT_BINARY_DIR}/mrfluidConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mrfluid)
