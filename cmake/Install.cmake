# Installs headers, the io library and an exported package so that consumers can call
# find_package(steadyfeed CONFIG REQUIRED) and link steadyfeed::steadyfeed, or
# find_package(steadyfeed CONFIG REQUIRED COMPONENTS core) and link steadyfeed::core.
include(CMakePackageConfigHelpers)

install(DIRECTORY include/steadyfeed DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Two export sets, so that find_package(steadyfeed COMPONENTS core) loads the core alone.
install(TARGETS steadyfeed_core EXPORT steadyfeedCoreTargets
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT steadyfeedCoreTargets NAMESPACE steadyfeed::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/steadyfeed)
install(TARGETS steadyfeed steadyfeed_io EXPORT steadyfeedTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT steadyfeedTargets NAMESPACE steadyfeed::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/steadyfeed)
configure_package_config_file(cmake/steadyfeedConfig.cmake.in
  ${PROJECT_BINARY_DIR}/steadyfeedConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/steadyfeed)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/steadyfeedConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/steadyfeedConfig.cmake
  ${PROJECT_BINARY_DIR}/steadyfeedConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/steadyfeed)
install(FILES config/default.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/steadyfeed)
