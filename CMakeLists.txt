cmake_minimum_required(VERSION 3.20)

# The version lives here and only here; headers and packages get it from CMake.
project(Penumbra VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Adaptive soft shadows for linear and area lights")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PENUMBRA_BUILD_TESTS "Build the Catch2 test suite" ON)
option(BUILD_SHARED_LIBS "Build the stage libraries as shared libraries" OFF)
option(PENUMBRA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PENUMBRA_WERROR "Treat warnings as errors" OFF)
option(PENUMBRA_FUZZ "Build the libFuzzer targets (clang; implies ASan+UBSan)" OFF)
option(PENUMBRA_COVERAGE "Build with gcov instrumentation (scripts/coverage)" OFF)
# Off under sanitizers: a Python interpreter does not load an instrumented extension.
if(PENUMBRA_SANITIZE OR PENUMBRA_FUZZ OR PENUMBRA_COVERAGE)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(PENUMBRA_PYTHON "Build the Python module (pybind11)" ${python_default})

add_compile_options(-Wall -Wextra)
if(PENUMBRA_WERROR)
  add_compile_options(-Werror)
endif()
if(PENUMBRA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PENUMBRA_FUZZ needs clang (CXX=clang++)")
  endif()
  # Everything is instrumented for coverage; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PENUMBRA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PENUMBRA_COVERAGE)
  # Optimised as the Release build is (at -O1 without inlining the suite took 10 minutes, at -O2
  # a few); counters atomic, since the render threads update them at once (plain ones went
  # negative).
  add_compile_options(--coverage -fprofile-update=atomic -O2)
  add_link_options(--coverage)
endif()

# --- third-party packages (Debian 12; see docs/DEPENDENCIES.md for their quirks) -------------
find_package(PkgConfig REQUIRED)
find_package(OpenMesh REQUIRED)          # targets OpenMeshCore, OpenMeshTools (not namespaced)
find_package(embree 3.13 REQUIRED)       # target embree (not namespaced)
find_package(TBB REQUIRED)               # TBB::tbb
find_package(hwy REQUIRED)               # hwy::hwy (Google Highway: SIMD with run-time dispatch)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF REQUIRED)          # TinyGLTF::TinyGLTF (Debian builds it as a shared library)
find_package(OpenEXR 3 REQUIRED)         # OpenEXR::OpenEXR
find_package(PNG REQUIRED)               # PNG::PNG
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
# MPI (Open MPI from Debian) renders one frame across processes; on when found.
find_package(MPI COMPONENTS CXX QUIET)
option(PENUMBRA_MPI "Render across processes with MPI (mpirun)" ${MPI_CXX_FOUND})
if(PENUMBRA_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "PENUMBRA_MPI is on but no MPI was found (scripts/install-deps installs Open MPI)")
endif()
message(STATUS "Penumbra: MPI ${PENUMBRA_MPI}")
# OpenColorIO's CMake config is broken on Debian 12 (include path "/include"): use pkg-config.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO>=2.1)
# TIFF, JPEG, Radiance HDR and 16-bit PNG display images. By pkg-config: Debian's CMake config
# of OpenImageIO names its command-line tools, which live in another package (openimageio-tools).
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)
if(PENUMBRA_PYTHON)
  # The system interpreter, whose NumPy is Debian's (python3-numpy): a pyenv or virtualenv
  # python3 earlier on PATH may have none. -DPython_EXECUTABLE=... chooses another.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG REQUIRED)  # finds Python (Interpreter, Development.Module)
  message(STATUS "Penumbra: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")
endif()

include(GNUInstallDirs)
# The installed program finds its shared libraries beside it, wherever the prefix is moved.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

configure_file(lib/include/penumbra/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/penumbra/version.h @ONLY)

add_subdirectory(lib)
add_subdirectory(color)
add_subdirectory(app)
if(PENUMBRA_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(bench)
add_subdirectory(cmake)

if(PENUMBRA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
