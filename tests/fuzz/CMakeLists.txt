# Fuzz targets. With PENUMBRA_FUZZ=ON (clang): libFuzzer binaries fuzz_<target>, run by
# scripts/fuzz. Always: fuzz_<target>_regression, which replays the seed corpus and the crash
# inputs kept in tests/fuzz/regressions/<target>/ (a ctest each).
set(PENUMBRA_FUZZ_TARGETS scene_json mesh_obj mesh_ply mesh_off mesh_stl mesh_om mesh_gltf mesh_glb
    image_exr image_png
    output_paths output_pattern)

function(penumbra_fuzz_target name)
  if(name STREQUAL "scene_json")
    set(source fuzz_scene_json.cpp)
  elseif(name STREQUAL "output_paths")
    set(source fuzz_output_paths.cpp)
  elseif(name STREQUAL "output_pattern")
    set(source fuzz_output_pattern.cpp)
  elseif(name MATCHES "^mesh_(.*)")
    set(source fuzz_mesh.cpp)
    set(extension ".${CMAKE_MATCH_1}")
  elseif(name MATCHES "^image_(.*)")
    set(source fuzz_image.cpp)
    set(extension ".${CMAKE_MATCH_1}")
  endif()
  set(defs PENUMBRA_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  if(extension)
    list(APPEND defs PENUMBRA_FUZZ_EXTENSION="${extension}")
  endif()

  add_executable(fuzz_${name}_regression ${source} regression_main.cpp)
  target_link_libraries(fuzz_${name}_regression PRIVATE penumbra penumbra_color)
  target_compile_definitions(fuzz_${name}_regression PRIVATE ${defs})
  add_test(NAME fuzz_regression_${name}
           COMMAND fuzz_${name}_regression ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})

  if(PENUMBRA_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE penumbra penumbra_color)
    target_compile_definitions(fuzz_${name} PRIVATE ${defs})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

foreach(target ${PENUMBRA_FUZZ_TARGETS})
  penumbra_fuzz_target(${target})
endforeach()
