# A program that uses an installed Penumbra:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=/where/penumbra/is/installed
#   cmake --build build-embed && build-embed/embed MESH.obj out.png
cmake_minimum_required(VERSION 3.20)
project(penumbra_embed LANGUAGES CXX)

find_package(Penumbra 0.1 REQUIRED)

add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE Penumbra::penumbra Penumbra::color)
# The installed OCIO config, wherever the package was installed.
target_compile_definitions(embed PRIVATE PENUMBRA_DATA_DIR="${Penumbra_DATA_DIR}")
