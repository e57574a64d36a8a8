# Penumbra's stages, one library each; data flows downwards:
#   penumbra_scene    geometry (OpenMesh), scene types and loaders (nlohmann-json), lights' closed forms
#   penumbra_backend  intersection backend (Embree 3)
#   penumbra_render   integrators and the render driver (TBB)
# Each third-party library is linked PRIVATE by exactly one stage.

set(PENUMBRA_PUBLIC_INCLUDE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# A light type is one file of src/lights/ (docs/DESIGN.md, "How to add a light type"): the folder
# is its registration in the build.
file(GLOB PENUMBRA_LIGHT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/lights/*.cpp)

add_library(penumbra_scene
  ${PENUMBRA_LIGHT_SOURCES}
  src/core/atomic_file.cpp
  src/core/file_write.cpp
  src/core/cancel.cpp
  src/core/input_file.cpp
  src/core/output_pattern.cpp
  src/core/output_set.cpp
  src/core/camera.cpp
  src/core/image.cpp
  src/core/integrator_settings.cpp
  src/core/mesh.cpp
  src/core/texture.cpp
  src/core/plugins.cpp
  src/core/scene.cpp
  src/geometry/declared_counts.cpp
  src/geometry/duplicate_faces.cpp
  src/geometry/flat_importer.cpp
  src/geometry/gltf_reader.cpp
  src/geometry/isolated_read.cpp
  src/geometry/mesh_analysis.cpp
  src/geometry/mesh_transfer.cpp
  src/geometry/mesh_io.cpp
  src/geometry/readable_copy.cpp
  src/geometry/mesh_readers.cpp
  src/geometry/obj_corners.cpp
  src/geometry/obj_materials.cpp
  src/geometry/smoothing.cpp
  src/metrics/flip.cpp
  src/metrics/metrics.cpp
  src/scene/bare_mesh_scene.cpp
  src/scene/file_materials.cpp
  src/scene/json_scene.cpp
  src/scene/json_document.cpp
  src/scene/loader_registry.cpp
  src/scene/transform.cpp
  src/shading/ggx.cpp
  src/shading/glossy_lobe.cpp
  src/shading/ltc.cpp)
target_include_directories(penumbra_scene PUBLIC ${PENUMBRA_PUBLIC_INCLUDE})
target_link_libraries(penumbra_scene PRIVATE OpenMeshCore TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
  ${CMAKE_DL_LIBS})
# OpenMesh's headers trigger warnings of their own; they are not ours to fix.
set_source_files_properties(src/geometry/mesh_io.cpp src/geometry/isolated_read.cpp
  src/geometry/duplicate_faces.cpp
  src/geometry/flat_importer.cpp PROPERTIES
  COMPILE_OPTIONS "-Wno-deprecated-copy;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")

# OpenMesh's readers run in this helper program (src/geometry/isolated_read.h). The library finds
# it beside itself (../libexec/penumbra/), at the install prefix, or in the build tree.
add_executable(penumbra_read_mesh src/geometry/mesh_reader_main.cpp)
set_target_properties(penumbra_read_mesh PROPERTIES OUTPUT_NAME penumbra-read-mesh
  INSTALL_RPATH "$ORIGIN/../../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(penumbra_read_mesh PRIVATE penumbra_scene)
target_compile_definitions(penumbra_scene PRIVATE
  PENUMBRA_MESH_READER_INSTALLED="${CMAKE_INSTALL_FULL_LIBEXECDIR}/penumbra/penumbra-read-mesh"
  PENUMBRA_MESH_READER_BUILT="$<TARGET_FILE:penumbra_read_mesh>")
install(TARGETS penumbra_read_mesh RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/penumbra)

# The fit behind the glossy lobe's table (src/shading/ltc.h): run by hand when the lobe changes,
#   penumbra-fit-ltc lib/src/shading/ltc_table.inc
# never by the build, which uses the committed table.
add_executable(penumbra_fit_ltc src/shading/fit_ltc_main.cpp)
set_target_properties(penumbra_fit_ltc PROPERTIES OUTPUT_NAME penumbra-fit-ltc)
target_link_libraries(penumbra_fit_ltc PRIVATE penumbra_scene Threads::Threads)

add_library(penumbra_backend src/backend/ray_queries.cpp src/backend/occluder_tree.cpp)
target_link_libraries(penumbra_backend PUBLIC penumbra_scene PRIVATE embree)

# The integrator stage likewise: an estimator is one file of src/integrator/ and its line in the
# registry (docs/DESIGN.md, "How to add an integrator").
file(GLOB PENUMBRA_INTEGRATOR_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/integrator/*.cpp)

add_library(penumbra_render
  ${PENUMBRA_INTEGRATOR_SOURCES}
  src/render/renderer.cpp
  src/render/budget_waves.cpp
  src/render/render_report.cpp
  src/render/quality_pilot.cpp
  src/render/tile_renderer.cpp
  src/render/tile_run.cpp
  src/render/render_settings.cpp
  src/render/supersampled_reference.cpp)
target_link_libraries(penumbra_render PUBLIC penumbra_scene PRIVATE penumbra_backend TBB::tbb hwy::hwy
  nlohmann_json::nlohmann_json)
# Highway's per-target recompilation includes shaft_kernel.cpp by its path under src/.
target_include_directories(penumbra_render PRIVATE src)

# The whole library for consumers.
add_library(penumbra INTERFACE)
target_link_libraries(penumbra INTERFACE penumbra_render penumbra_backend penumbra_scene)
add_library(Penumbra::penumbra ALIAS penumbra)
# Whatever links the library reads meshes through the helper: build it first.
add_dependencies(penumbra penumbra_read_mesh)

set_target_properties(penumbra_scene PROPERTIES EXPORT_NAME scene)
set_target_properties(penumbra_backend PROPERTIES EXPORT_NAME backend)
set_target_properties(penumbra_render PROPERTIES EXPORT_NAME render)
target_compile_features(penumbra_scene PUBLIC cxx_std_17)
install(TARGETS penumbra_scene penumbra_backend penumbra_render penumbra EXPORT PenumbraTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/penumbra DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/generated/penumbra/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/penumbra)
