# Installs the `doe` command into bin/, and the libraries a SLAM system can use on their own -
# doe::core and doe::filter - with their headers under include/doe/ and a CMake package:
#   find_package(doe REQUIRED)   target_link_libraries(my_slam PRIVATE doe::filter)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS doe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS doe_core doe_filter EXPORT doeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(layer core filter)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/doe/${layer}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(EXPORT doeTargets NAMESPACE doe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/doe)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/doeConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/doeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/doe)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/doeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/doeConfig.cmake ${PROJECT_BINARY_DIR}/doeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/doe)
