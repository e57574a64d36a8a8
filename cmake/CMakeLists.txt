# The installed package: CMake config files, pkg-config file and the bundled data.
include(CMakePackageConfigHelpers)
set(PENUMBRA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Penumbra)

install(EXPORT PenumbraTargets NAMESPACE Penumbra:: DESTINATION ${PENUMBRA_CMAKE_DIR})
configure_package_config_file(PenumbraConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfig.cmake
                              INSTALL_DESTINATION ${PENUMBRA_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/PenumbraConfigVersion.cmake
        DESTINATION ${PENUMBRA_CMAKE_DIR})

# pkg-config: the third-party libraries are private (needed with --static only).
if(BUILD_SHARED_LIBS)
  set(PENUMBRA_PC_LIBS_PRIVATE "")
else()
  set(PENUMBRA_PC_LIBS_PRIVATE "-lOpenMeshCore -lembree3 -ltinygltf")
endif()
file(RELATIVE_PATH PENUMBRA_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(penumbra.pc.in ${CMAKE_CURRENT_BINARY_DIR}/penumbra.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/penumbra.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Data a program finds at run time: the OCIO config, the default scene and its meshes.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ocio ${PROJECT_SOURCE_DIR}/data/scenes
                  ${PROJECT_SOURCE_DIR}/data/meshes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/penumbra)
