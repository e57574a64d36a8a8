add_subdirectory(fuzz)

find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(penumbra_tests
  test_backend.cpp
  test_irradiance.cpp
  test_mesh_io.cpp
  test_smoothing.cpp
  test_mesh_colors.cpp
  test_gltf.cpp
  test_terminator.cpp
  test_openmesh_files.cpp
  test_flip.cpp
  test_metrics.cpp
  test_scene.cpp
  test_render.cpp
  test_antialiasing.cpp
  test_sky.cpp
  test_adaptive.cpp
  test_many_lights.cpp
  test_integrator_parts.cpp
  test_robustness.cpp
  test_output_pattern.cpp
  test_output_set.cpp
  test_color.cpp
  test_display_image.cpp
  test_docs.cpp
  test_quality.cpp
  test_estimator_conformance.cpp
  test_exact.cpp
  test_glossy.cpp
  test_emissive.cpp
  estimators/plain_ratio.cpp)
target_link_libraries(penumbra_tests PRIVATE penumbra penumbra_color Catch2::Catch2WithMain
                      hwy::hwy)  # the shaft kernel's test runs every compiled target
# The plugin test loads a plugin that resolves Penumbra's functions against the test program.
set_target_properties(penumbra_tests PROPERTIES ENABLE_EXPORTS ON)

# A plugin for a made-up mesh format (".tri"), built the way users build theirs: headers only.
add_library(penumbra_test_plugin MODULE plugin/tri_format.cpp)
target_include_directories(penumbra_test_plugin PRIVATE ${PROJECT_SOURCE_DIR}/lib/include
                           ${PROJECT_BINARY_DIR}/generated)
add_dependencies(penumbra_tests penumbra_test_plugin)
target_compile_definitions(penumbra_tests PRIVATE
  PENUMBRA_TEST_PLUGIN="$<TARGET_FILE:penumbra_test_plugin>")

# Every public header compiles on its own, with only Penumbra's include directories: no
# third-party header (Embree, OpenMesh, OCIO, OpenEXR, Boost) can hide in one.
file(GLOB PENUMBRA_PUBLIC_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}
     ${PROJECT_SOURCE_DIR}/lib/include/penumbra/*.h ${PROJECT_SOURCE_DIR}/color/include/penumbra/color/*.h)
set(header_sources)
foreach(header ${PENUMBRA_PUBLIC_HEADERS})
  string(MAKE_C_IDENTIFIER ${header} name)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/headers/${name}.cpp)
  file(GENERATE OUTPUT ${source} CONTENT "#include \"${PROJECT_SOURCE_DIR}/${header}\"\n")
  list(APPEND header_sources ${source})
endforeach()
add_library(public_headers_compile_alone OBJECT ${header_sources})
target_include_directories(public_headers_compile_alone PRIVATE ${PROJECT_SOURCE_DIR}/lib/include
                           ${PROJECT_SOURCE_DIR}/color/include ${PROJECT_BINARY_DIR}/generated)
add_dependencies(penumbra_tests public_headers_compile_alone)
# Tests also reach into the stages' private headers (samplers, light sampling).
target_include_directories(penumbra_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(penumbra_tests PRIVATE PENUMBRA_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# A user's $OCIO must not change what the tests see. (Sanitizer options, which need a second
# variable, are set by scripts/run-tests: catch_discover_tests cannot pass a list here.)
catch_discover_tests(penumbra_tests PROPERTIES ENVIRONMENT "OCIO=")

# docs/DESIGN.md's stage table against the sources' includes.
add_test(NAME stage_rules COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stage_rules_test.sh
         ${PROJECT_SOURCE_DIR})
# No function over 100 lines and no file over 600 in lib/, color/ and app/ (scripts/check-sizes).
add_test(NAME sizes COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-sizes --root
         ${PROJECT_SOURCE_DIR})
# The command line, end to end: exit codes, messages, files written or left alone.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:penumbra_app>
                                 ${PROJECT_SOURCE_DIR}/data $<TARGET_FILE:penumbra_test_plugin>)
set_tests_properties(cli PROPERTIES ENVIRONMENT "OCIO=")
# Across processes with mpirun (app/distributed/world.h), when built with MPI.
if(PENUMBRA_MPI)
  add_test(NAME mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh $<TARGET_FILE:penumbra_app>
                                ${PROJECT_SOURCE_DIR}/data)
endif()
# Files, signals and special files (docs/RELIABILITY.md), end to end.
add_test(NAME reliability COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.sh
                                  $<TARGET_FILE:penumbra_app> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(reliability PROPERTIES ENVIRONMENT "OCIO=")
# A hostile pass of generated command lines over batches, frames, sky maps, configs, full disks
# and signals: no crash, hang, lost file, false success or temporary left (60 of them here;
# tests/hostile_pass.py --runs 480 --mpi for the full pass).
add_test(NAME hostile_pass COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/hostile_pass.py
                                   $<TARGET_FILE:penumbra_app> ${PROJECT_SOURCE_DIR}/data --runs 60 --seed 11)
set_tests_properties(hostile_pass PROPERTIES ENVIRONMENT "OCIO=" TIMEOUT 900)
# A real full disk on a small tmpfs: root only (CI runs as root), skipped elsewhere.
add_test(NAME full_disk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_test.sh
                                $<TARGET_FILE:penumbra_app> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(full_disk PROPERTIES ENVIRONMENT "OCIO=" SKIP_RETURN_CODE 77)

# The Python module (tests/python/), with the interpreter it was built for, from the build tree.
if(PENUMBRA_PYTHON)
  add_test(NAME python COMMAND ${Python_EXECUTABLE} -m unittest discover -v
                               -s ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES TIMEOUT 600 ENVIRONMENT
    "OCIO=;PYTHONPATH=${PROJECT_BINARY_DIR}/python;PENUMBRA_CLI=$<TARGET_FILE:penumbra_app>;PENUMBRA_DATA=${PROJECT_SOURCE_DIR}/data")
  # The example script runs as the README says, small.
  add_test(NAME python_example COMMAND bash -c
    "out=$(mktemp -d) && ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/render_mesh.py ${PROJECT_SOURCE_DIR}/data/meshes/bunny.obj $out/bunny --width 96 && test -s $out/bunny.exr && test -s $out/bunny.png; status=$?; rm -rf $out; exit $status")
  set_tests_properties(python_example PROPERTIES ENVIRONMENT "OCIO=;PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()

# The benchmark suite's quick mode on one scene (metrics sane, table and pictures produced).
add_test(NAME bench_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_quick_test.sh
                                 $<TARGET_FILE:penumbra_bench> $<TARGET_FILE:penumbra_app> ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_quick PROPERTIES ENVIRONMENT "OCIO=")

# The installed package, as users consume it: cmake --install into a temporary prefix, then the
# example in examples/embed built with find_package(Penumbra), and a tiny program built with
# pkg-config. (Not under sanitizers: the consumers are built without them.)
if(NOT PENUMBRA_SANITIZE)
  add_test(NAME installed_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} "$<$<BOOL:${PENUMBRA_PYTHON}>:${Python_EXECUTABLE}>"
                   "${PENUMBRA_PYTHON_DIR}")
  set_tests_properties(installed_package PROPERTIES ENVIRONMENT "OCIO=" TIMEOUT 600)
endif()
