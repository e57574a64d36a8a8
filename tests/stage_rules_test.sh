#!/usr/bin/env bash
# docs/DESIGN.md's stage table, checked against the sources: each third-party library is
# included only where its row says, public headers include no third-party header, and the app
# includes no private header. A stage that starts using what its row forbids fails here.
#   stage_rules_test.sh SOURCE_DIR
set -u
root=$1
failures=0
cd "$root" || exit 1

# header prefix | the only files or folders (prefixes of paths) that may include it
rules=(
  "OpenMesh/|lib/src/geometry/"
  "tiny_gltf|lib/src/geometry/gltf_reader.cpp"
  "nlohmann/|lib/src/scene/ lib/src/render/render_report.cpp app/"
  "embree3/|lib/src/backend/"
  "hwy/|lib/src/integrator/shaft_kernel.cpp"
  "OpenColorIO/|color/src/"
  "OpenEXR/|color/src/"
  "Imath/|color/src/"
  "png.h|color/src/png_io.cpp"
  "OpenImageIO/|color/src/oiio_module.cpp"
  "mpi.h|app/distributed/"
  "boost/|app/"
  "tbb/|lib/src/render/ color/src/ app/"
  "pybind11/|python/src/"
)
sources=$(find lib app color python -name '*.cpp' -o -name '*.h' | sort)
for rule in "${rules[@]}"; do
  prefix=${rule%%|*} allowed=${rule#*|}
  for file in $(grep -l "#include <$prefix" $sources); do
    ok=0
    for place in $allowed; do
      case $file in "$place"*) ok=1 ;; esac
    done
    [ $ok -eq 1 ] || { echo "FAIL: $file includes <$prefix...>, allowed only in: $allowed"; failures=$((failures + 1)); }
  done
done
# Public headers: the standard library and Penumbra's own headers only.
for file in $(find lib/include color/include -name '*.h'); do
  for rule in "${rules[@]}"; do
    prefix=${rule%%|*}
    grep -q "#include <$prefix" "$file" && { echo "FAIL: public header $file includes <$prefix...>"; failures=$((failures + 1)); }
  done
done
# The app and the Python module use the public API only.
if grep -n '#include "\(\.\./\)*lib/src\|#include "\.\./\(lib\|color\)' $(find app python -name '*.cpp' -o -name '*.h'); then
  echo "FAIL: the app or the Python module includes private headers (above)"; failures=$((failures + 1))
fi
[ $failures -eq 0 ] && echo "stage rules: all hold" || echo "$failures failure(s)"
[ $failures -eq 0 ]
