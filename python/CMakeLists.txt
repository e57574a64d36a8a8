# The Python module: the package `penumbra` (penumbra/*.py, its type stubs) around the extension
# penumbra/_penumbra*.so, assembled in ${PROJECT_BINARY_DIR}/python so that the build tree
# imports it (PYTHONPATH=build/python), and installed to PENUMBRA_PYTHON_DIR.

pybind11_add_module(penumbra_python MODULE NO_EXTRAS
  src/module.cpp
  src/array_views.cpp
  src/mesh_bindings.cpp
  src/scene_bindings.cpp
  src/render_bindings.cpp
  src/color_bindings.cpp)
set(PENUMBRA_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python/penumbra)
set_target_properties(penumbra_python PROPERTIES OUTPUT_NAME _penumbra
  LIBRARY_OUTPUT_DIRECTORY ${PENUMBRA_PYTHON_BUILD_DIR})
target_link_libraries(penumbra_python PRIVATE penumbra penumbra_color)

# The package's Python files, copied beside the extension when they change.
set(PENUMBRA_PYTHON_FILES __init__.py _items.py color.py __init__.pyi color.pyi py.typed)
set(copied)
foreach(file ${PENUMBRA_PYTHON_FILES})
  add_custom_command(OUTPUT ${PENUMBRA_PYTHON_BUILD_DIR}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/penumbra/${file}
            ${PENUMBRA_PYTHON_BUILD_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/penumbra/${file})
  list(APPEND copied ${PENUMBRA_PYTHON_BUILD_DIR}/${file})
endforeach()
# Where the package finds the helper program, the OpenImageIO module and the bundled data: in
# the build tree the paths compiled in; installed, relative to itself, so a moved prefix works.
file(WRITE ${PENUMBRA_PYTHON_BUILD_DIR}/_layout.py
     "# The build tree's: the library finds everything by the paths compiled into it.\nPREFIX = None\n")

# Debian's python3 imports from <prefix>/lib/python3.X/dist-packages under /usr/local; other
# Pythons from site-packages.
set(default_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print(any(p.endswith('/dist-packages') for p in sys.path))"
                OUTPUT_VARIABLE debian_python OUTPUT_STRIP_TRAILING_WHITESPACE)
if(debian_python STREQUAL "True")
  set(default_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
set(PENUMBRA_PYTHON_DIR ${default_dir} CACHE STRING
    "Where the Python package is installed, relative to the prefix")
file(RELATIVE_PATH to_prefix /prefix/${PENUMBRA_PYTHON_DIR}/penumbra /prefix)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/installed/_layout.py
     "# The installed package's: the prefix relative to this folder, and the paths in it.\n"
     "PREFIX = '${to_prefix}'\n"
     "MESH_READER = '${CMAKE_INSTALL_LIBEXECDIR}/penumbra/penumbra-read-mesh'\n"
     "MODULE_DIR = '${CMAKE_INSTALL_LIBDIR}/penumbra'\n"
     "DATA_DIR = '${CMAKE_INSTALL_DATADIR}/penumbra'\n")
add_custom_target(penumbra_python_files ALL DEPENDS ${copied})
add_dependencies(penumbra_python penumbra_python_files penumbra_read_mesh penumbra_oiio)

file(RELATIVE_PATH to_libdir /prefix/${PENUMBRA_PYTHON_DIR}/penumbra /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(penumbra_python PROPERTIES INSTALL_RPATH "$ORIGIN/${to_libdir}")
install(TARGETS penumbra_python LIBRARY DESTINATION ${PENUMBRA_PYTHON_DIR}/penumbra)
list(TRANSFORM PENUMBRA_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/penumbra/)
install(FILES ${PENUMBRA_PYTHON_FILES} ${CMAKE_CURRENT_BINARY_DIR}/installed/_layout.py
        DESTINATION ${PENUMBRA_PYTHON_DIR}/penumbra)
