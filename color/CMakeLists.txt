# The colour stage: OCIO output transforms and image IO (OpenEXR, libpng, OpenImageIO for the
# other display formats). Only here.
# A display image format is one file of src/formats/ and its line in src/display_writers.cpp
# (docs/DESIGN.md §6.5): the folder is its registration in the build.
file(GLOB PENUMBRA_DISPLAY_FORMATS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/formats/*.cpp)

add_library(penumbra_color
  ${PENUMBRA_DISPLAY_FORMATS}
  src/output_transform.cpp
  src/display_image.cpp
  src/display_writers.cpp
  src/exr_io.cpp
  src/image_readers.cpp
  src/png_io.cpp)
target_include_directories(penumbra_color PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(penumbra_color PUBLIC penumbra_scene
  PRIVATE PkgConfig::OCIO OpenEXR::OpenEXR PNG::PNG TBB::tbb ${CMAKE_DL_LIBS})
target_compile_definitions(penumbra_color PRIVATE
  PENUMBRA_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  PENUMBRA_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/penumbra"
  PENUMBRA_BUILD_MODULE_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  PENUMBRA_INSTALL_MODULE_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/penumbra"
  PENUMBRA_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")

# OpenImageIO in a module of its own, loaded when a TIFF, JPEG, HDR or 16-bit PNG is written
# (src/oiio_module.h: linked in, its dependencies took 0.5 s from every command's start).
add_library(penumbra_oiio MODULE src/oiio_module.cpp)
target_link_libraries(penumbra_oiio PRIVATE PkgConfig::OIIO)
add_dependencies(penumbra_color penumbra_oiio)
install(TARGETS penumbra_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/penumbra)
add_library(Penumbra::color ALIAS penumbra_color)
set_target_properties(penumbra_color PROPERTIES EXPORT_NAME color)
install(TARGETS penumbra_color EXPORT PenumbraTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/penumbra DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
