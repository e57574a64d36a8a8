#!/usr/bin/env bash
# End-to-end checks of the penumbra command: help, a real render, and bad input that must fail
# with a clear message, a non-zero exit code, and no output file created or overwritten.
# usage: cli_test.sh PENUMBRA_BINARY DATA_DIR
set -u
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0

pass() { passes=$((passes + 1)); }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_failure NAME EXPECTED_MESSAGE_SUBSTRING ARGS...: non-zero exit, message on stderr, and
# neither out.exr nor out.png changed.
expect_failure() {
  local name=$1 message=$2
  shift 2
  printf 'good' >"$work/out.exr"
  rm -f "$work/out.png"
  "$bin" "$@" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  if [ $rc -eq 0 ]; then fail "$name: exit code 0"; return; fi
  grep -qF -- "$message" "$work/stderr" || { fail "$name: stderr lacks '$message':"; cat "$work/stderr"; return; }
  [ "$(cat "$work/out.exr")" = good ] || { fail "$name: out.exr was overwritten"; return; }
  [ ! -e "$work/out.png" ] || { fail "$name: out.png was created"; return; }
  ls -a "$work" | grep -q '\.tmp-' && { fail "$name: temporary file left behind"; return; }
  pass
}

# --help on every command
"$bin" --help | grep -q "render" && pass || fail "penumbra --help"
"$bin" render --help | grep -q -- "--spp" && pass || fail "penumbra render --help"
"$bin" bogus >/dev/null 2>&1 && fail "unknown command exits 0" || pass

# A real render of a bare mesh: EXR, PNG and stats appear; stats have the documented keys.
if "$bin" render "$data/meshes/bunny.obj" -o "$work/bunny.exr" --png "$work/bunny.png" --stats "$work/stats.json" \
     --width 64 --height 48 --spp 8 --quiet >"$work/stdout" 2>"$work/stderr"; then
  pass
  for f in bunny.exr bunny.png stats.json; do [ -s "$work/$f" ] && pass || fail "render did not write $f"; done
  for key in visibility_tests camera_rays triangles width height integrator seconds load build render output; do
    grep -q "\"$key\"" "$work/stats.json" && pass || fail "stats.json lacks $key"
  done
  grep -q '"camera_rays": 3072' "$work/stats.json" && pass || fail "stats.json camera_rays is not 64*48"
  grep -q "wrote $work/bunny.png" "$work/stdout" && pass || fail "render does not say where the PNG is"
else
  fail "render of bunny.obj failed: $(cat "$work/stderr")"
fi
"$bin" render "$data/meshes/bunny.obj" -o "$work/line.exr" --light linear --width 32 --height 24 --spp 4 -q \
  && pass || fail "render --light linear"

# Bad input
expect_failure "missing scene" "no such file" render "$work/none.json" -o "$work/out.exr" --png "$work/out.png"
printf '{ "camera": ' >"$work/broken.json"
expect_failure "malformed JSON" "broken.json: line 1" render "$work/broken.json" -o "$work/out.exr" --png "$work/out.png"
sed 's/"rect"/"sphere"/' "$data/scenes/default.json" >"$work/sphere.json"
sed -i "s#\.\./meshes/#$data/meshes/#g" "$work/sphere.json"
expect_failure "unknown light type" "/lights/0/type: unknown light type 'sphere'" render "$work/sphere.json" -o "$work/out.exr" --png "$work/out.png"
expect_failure "zero resolution" "resolution 0x48 out of range" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --width 0 --height 48
expect_failure "absurd resolution" "out of range" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --width 100000
expect_failure "bad view" "unknown view 'Nope'" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --view Nope
expect_failure "bad config" "nonexistent.ocio" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --config "$work/nonexistent.ocio"
expect_failure "bad integrator" "unknown integrator 'magic'" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --integrator magic
expect_failure "bad spp" "samples per pixel 0 out of range" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --spp 0
expect_failure "no output" "no output given" render "$data/meshes/bunny.obj"
expect_failure "output not exr" "-o must name an .exr file" render "$data/meshes/bunny.obj" -o "$work/out.png"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 99\n' >"$work/bad.obj"
expect_failure "dropped face" "declares 2 faces" render "$work/bad.obj" -o "$work/out.exr" --png "$work/out.png"
expect_failure "unknown option" "unrecognised option" render "$data/meshes/bunny.obj" -o "$work/out.exr" --frobnicate

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
