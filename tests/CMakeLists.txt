find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(penumbra_tests
  test_backend.cpp
  test_irradiance.cpp
  test_mesh_io.cpp
  test_metrics.cpp
  test_scene.cpp
  test_render.cpp
  test_color.cpp)
target_link_libraries(penumbra_tests PRIVATE penumbra penumbra_color Catch2::Catch2WithMain)
# Tests also reach into the stages' private headers (samplers, light sampling).
target_include_directories(penumbra_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_compile_definitions(penumbra_tests PRIVATE PENUMBRA_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# A user's $OCIO must not change what the tests see. (Sanitizer options, which need a second
# variable, are set by scripts/run-tests: catch_discover_tests cannot pass a list here.)
catch_discover_tests(penumbra_tests PROPERTIES ENVIRONMENT "OCIO=")

# The command line, end to end: exit codes, messages, files written or left alone.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:penumbra_app>
                                 ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli PROPERTIES ENVIRONMENT "OCIO=")

# The benchmark suite's quick mode on one scene (metrics sane, table and pictures produced).
add_test(NAME bench_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_quick_test.sh
                                 $<TARGET_FILE:penumbra_bench> $<TARGET_FILE:penumbra_app> ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_quick PROPERTIES ENVIRONMENT "OCIO=")
