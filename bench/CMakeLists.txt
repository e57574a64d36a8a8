# Benchmarks: programs, never timed unit tests (docs/BENCHMARKS_HISTORY.md says how to run them).
add_executable(penumbra_bench penumbra_bench.cpp)
target_link_libraries(penumbra_bench PRIVATE penumbra penumbra_color)
target_compile_definitions(penumbra_bench PRIVATE PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Raw Embree calls beside the backend's, so the backend's overhead shows as a ratio.
add_executable(ray_throughput ray_throughput.cpp)
target_link_libraries(ray_throughput PRIVATE penumbra penumbra_backend embree TBB::tbb)
target_include_directories(ray_throughput PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)

# The 2-3M-triangle mesh of the load and build benchmarks (bench/fetch-assets runs it).
add_executable(make_big_mesh make_big_mesh.cpp)
target_link_libraries(make_big_mesh PRIVATE OpenMeshCore OpenMeshTools)
target_compile_options(make_big_mesh PRIVATE -w)

# Adaptive anti-aliasing against a supersampled reference: quality, time and tests.
add_executable(antialiasing antialiasing.cpp)
target_link_libraries(antialiasing PRIVATE penumbra penumbra_render)
target_include_directories(antialiasing PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_compile_definitions(antialiasing PRIVATE PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The sky's adaptive estimate against cosine-weighted Monte Carlo at equal error.
add_executable(sky_bench sky.cpp)
set_target_properties(sky_bench PROPERTIES OUTPUT_NAME sky)
target_link_libraries(sky_bench PRIVATE penumbra)
target_compile_definitions(sky_bench PRIVATE PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Many lights: the light selection against per-light adaptive at equal error.
add_executable(many_lights many_lights.cpp)
target_link_libraries(many_lights PRIVATE penumbra penumbra_color)
target_compile_definitions(many_lights PRIVATE PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Lit, umbra and penumbra pixels: where each variant's visibility tests go.
add_executable(visibility_classes visibility_classes.cpp)
target_link_libraries(visibility_classes PRIVATE penumbra penumbra_color)

# Display image encoders: every format's time, and libpng's 8-bit PNG against OpenImageIO's.
add_executable(display_formats display_formats.cpp)
target_link_libraries(display_formats PRIVATE penumbra penumbra_color PkgConfig::OIIO)
target_compile_definitions(display_formats PRIVATE PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
