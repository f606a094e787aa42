# cmake --install: the hofa executable, hofa::runtime with its headers, and the package
# (find_package(hofa) gives hofa::runtime, hofa::hofa and hofa_add_controller()).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS hofa hofa_runtime hofa_path_design EXPORT hofaTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY runtime/include/hofa DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(hofa_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/hofa)
install(EXPORT hofaTargets NAMESPACE hofa:: DESTINATION ${hofa_package_dir})
configure_package_config_file(cmake/hofaConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hofaConfig.cmake
  INSTALL_DESTINATION ${hofa_package_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hofaConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hofaConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hofaConfigVersion.cmake
  cmake/hofaAddController.cmake DESTINATION ${hofa_package_dir})
