# Install rules: the program, the assets, the area libraries with their
# headers, and a CMake package (find_package(hybridnav)).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(HYBRIDNAV_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/hybridnav)

# First of the install rules (CMP0082 keeps them in order): a prefix that
# cannot be written is reported before anything is installed, not half-way.
install(CODE [[
  set(hybridnav_prefix "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}")
  execute_process(COMMAND "${CMAKE_COMMAND}" -E make_directory "${hybridnav_prefix}"
                  RESULT_VARIABLE hybridnav_failed ERROR_QUIET)
  if(NOT hybridnav_failed)
    execute_process(COMMAND "${CMAKE_COMMAND}" -E touch "${hybridnav_prefix}/.hybridnav_install_probe"
                    RESULT_VARIABLE hybridnav_failed ERROR_QUIET)
    file(REMOVE "${hybridnav_prefix}/.hybridnav_install_probe")
  endif()
  if(hybridnav_failed)
    message(FATAL_ERROR "install prefix ${hybridnav_prefix} is not a writable folder; nothing was installed")
  endif()
]])

# An area's library as hybridnav::<name> of the package, and its headers.
function(hybridnav_install_area target name include_dir)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT hybridnavTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${include_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# After the areas: the export set, the package configuration and the assets.
function(hybridnav_install_package)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hybridnav/assets)
  install(EXPORT hybridnavTargets NAMESPACE hybridnav:: DESTINATION ${HYBRIDNAV_INSTALL_CMAKEDIR})
  set(HYBRIDNAV_VTK_COMPONENTS ${HYBRIDNAV_VTK_COMPONENTS})
  if(HYBRIDNAV_BUILD_PROGRAM AND HYBRIDNAV_HAVE_MPI)
    set(HYBRIDNAV_PACKAGE_MPI ON)
  else()
    set(HYBRIDNAV_PACKAGE_MPI OFF)
  endif()
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hybridnavConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/hybridnavConfig.cmake
                                INSTALL_DESTINATION ${HYBRIDNAV_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/hybridnavConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/hybridnavConfig.cmake ${PROJECT_BINARY_DIR}/hybridnavConfigVersion.cmake
                ${PROJECT_SOURCE_DIR}/cmake/hybridnav_geographiclib_target.cmake
          DESTINATION ${HYBRIDNAV_INSTALL_CMAKEDIR})
endfunction()
