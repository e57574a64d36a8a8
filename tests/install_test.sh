#!/usr/bin/env bash
# The installed package works for its users: install the build into a temporary prefix, build
# examples/embed against it with find_package(Penumbra) and run it, and build a tiny program
# with pkg-config.
# With PYTHON (the interpreter the module was built for), the Python package imports from the
# prefix and renders the installed default scene, with the build tree moved out of its way.
# usage: install_test.sh BUILD_DIR SOURCE_DIR [PYTHON PYTHON_DIR]
set -euo pipefail
build=$1
src=$2
python=${3:-}
python_dir=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" >/dev/null
for f in bin/penumbra include/penumbra/penumbra.h include/penumbra/version.h include/penumbra/color/output_transform.h \
         lib/cmake/Penumbra/PenumbraConfig.cmake lib/cmake/Penumbra/PenumbraConfigVersion.cmake \
         lib/pkgconfig/penumbra.pc share/penumbra/ocio/config.ocio share/penumbra/scenes/default.json; do
  [ -e "$prefix/$f" ] || { echo "FAIL: not installed: $f"; exit 1; }
done

# The installed program renders the installed default scene.
"$prefix/bin/penumbra" render "$prefix/share/penumbra/scenes/default.json" -o "$work/default.exr" \
  --png "$work/default.png" --width 80 --height 60 -q >/dev/null
[ -s "$work/default.png" ] || { echo "FAIL: installed penumbra did not render"; exit 1; }

# find_package(Penumbra) from the example's own CMakeLists.txt.
cmake -S "$src/examples/embed" -B "$work/embed" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/embed" >/dev/null
"$work/embed/embed" "$prefix/share/penumbra/meshes/bunny.obj" "$work/embed.png" 64 48
[ -s "$work/embed.png" ] || { echo "FAIL: the example wrote no PNG"; exit 1; }

# pkg-config: a static Penumbra needs --static for its private libraries.
cat >"$work/tiny.cpp" <<'CPP'
#include <cstdio>
#include "penumbra/penumbra.h"
int main() {
  penumbra::Scene scene;
  const float xyz[] = {-1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1};
  const uint32_t idx[] = {0, 2, 1, 0, 3, 2};
  scene.add_mesh(penumbra::make_triangle_mesh(xyz, 4, idx, 2));
  scene.add_light(penumbra::PolygonLight{{{-0.2f, 1, -0.2f}, {0.2f, 1, 0}, {-0.2f, 1, 0.2f}}, {5, 5, 5}});
  scene.camera = penumbra::Camera::framing(scene.bounds(), 16, 16);
  const penumbra::RenderResult r = penumbra::render(scene);
  double light = 0;  // two triangles: solved exactly, with no visibility test
  for (float v : r.image.at("R").values) light += v;
  std::printf("penumbra %s: %d tests, light %g\n", PENUMBRA_VERSION_STRING,
              int(r.stats.visibility_tests), light);
  return light > 0 ? 0 : 1;
}
CPP
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
[ "$(pkg-config --modversion penumbra)" = "$(grep -o 'project(Penumbra VERSION [0-9.]*' "$src/CMakeLists.txt" | cut -d' ' -f3)" ] \
  || { echo "FAIL: penumbra.pc version"; exit 1; }
static=--static
[ -e "$prefix/lib/libpenumbra_scene.so" ] && static=
# shellcheck disable=SC2046
c++ -O1 "$work/tiny.cpp" -o "$work/tiny" $(pkg-config --cflags --libs $static penumbra) -Wl,-rpath,"$prefix/lib"
"$work/tiny"
# The Python package from the prefix: the helper program, the OpenImageIO module and the
# bundled config found relative to it (the paths compiled in name another prefix).
if [ -n "$python" ]; then
  mv "$prefix" "$work/moved"
  prefix=$work/moved
  (cd "$work" && env -u PENUMBRA_MESH_READER -u PENUMBRA_DATA_DIR -u PENUMBRA_MODULE_DIR \
     PYTHONPATH="$prefix/$python_dir" "$python" - "$prefix" <<'PY'
import os, sys
import penumbra
prefix = sys.argv[1]
assert penumbra.__file__.startswith(prefix), penumbra.__file__
r = penumbra.render(penumbra.load_scene(prefix + "/share/penumbra/scenes/default.json"), width=80)
print(r.image.shape, r.stats["visibility_tests"])
assert r.image.shape == (60, 80, 7) and r.stats["visibility_tests"] > 0
assert os.environ["PENUMBRA_MESH_READER"].startswith(prefix), os.environ["PENUMBRA_MESH_READER"]
penumbra.color.write_image("x.tif", penumbra.color.transform(r), bit_depth=16)
assert penumbra.color.read_image("x.tif").shape == (60, 80, 3)
PY
  ) || { echo "FAIL: the installed Python package"; exit 1; }
fi
echo "installed package OK"
