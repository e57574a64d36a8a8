#!/usr/bin/env bash
# End-to-end checks of the penumbra command: help, a real render, and bad input that must fail
# with a clear message, a non-zero exit code, and no output file created or overwritten.
# usage: cli_test.sh PENUMBRA_BINARY DATA_DIR [TEST_PLUGIN]
set -u
bin=$1
data=$2
plugin=${3:-}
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
"$bin" render --help | grep -q -- "--light-samples" && pass || fail "penumbra render --help"
# Ranges are in the help, not only in the error.
"$bin" render --help | grep -A1 -- "--sky-rings" | grep -q "(1 to 8)" \
  && "$bin" render --help | tr -s ' \n' ' ' | grep -q -- "--width arg image width .*(1 to 16384) (default the scene's)" \
  && pass || fail "render --help does not show the ranges"
# --spp is the old name of --light-samples: it still works, and says so.
"$bin" render "$data/meshes/bunny.obj" -o "$work/spp.exr" --integrator brute --spp 2 --width 16 >/dev/null 2>"$work/stderr" \
  && grep -q "warning: --spp is the old name of --light-samples" "$work/stderr" && pass \
  || fail "--spp does not warn: $(cat "$work/stderr")"
"$bin" bogus >/dev/null 2>&1 && fail "unknown command exits 0" || pass

# Without --quiet: where the files went (stdout), and progress as lines (stderr is not a terminal).
PENUMBRA_PROGRESS_INTERVAL=0.001 "$bin" render "$data/meshes/bunny.obj" -o "$work/loud.exr" --png "$work/loud.png" \
  --width 96 --height 72 >"$work/stdout" 2>"$work/stderr"
grep -q "wrote $work/loud.png" "$work/stdout" && pass || fail "render does not say where the PNG is"
grep -Eq "^rendering: +[0-9]+%, [0-9.]+ s elapsed, about [0-9.]+ s left$" "$work/stderr" && pass \
  || fail "no progress lines on a non-terminal stderr: $(head -c 300 "$work/stderr")"
grep -q $'\r' "$work/stderr" && fail "a redrawn bar went to a non-terminal stderr" || pass

# A quality goal: the pilot's trials are said on stderr (nothing with --quiet), its choice too.
"$bin" render "$data/meshes/bunny.obj" -o "$work/goal.exr" --width 96 --height 72 --pixel-samples 1 \
  --target-error 0.02 >/dev/null 2>"$work/stderr"
grep -Eq "^quality pilot: reference at split_tolerance [0-9.e-]+, [0-9]+ tiles: [0-9.]+ tests/pixel" "$work/stderr" \
  && pass || fail "no pilot lines: $(head -c 300 "$work/stderr")"
grep -q "^target error 0.02: split_tolerance" "$work/stderr" && pass || fail "the pilot's choice is not said"
"$bin" render "$data/meshes/bunny.obj" -o "$work/goal.exr" --width 96 --height 72 --pixel-samples 1 \
  --budget 8 --quiet >/dev/null 2>"$work/stderr"
[ ! -s "$work/stderr" ] && pass || fail "render --budget --quiet printed: $(cat "$work/stderr")"

# Options that do nothing here are said; --strict makes that an error and writes nothing.
"$bin" render "$data/meshes/bunny.obj" -o "$work/plain.exr" --look "Plus One Stop" --width 32 >/dev/null 2>"$work/stderr"
grep -q "warning: --look has no effect without --png" "$work/stderr" && pass || fail "--look without --png is not said: $(cat "$work/stderr")"
if "$bin" render "$data/meshes/bunny.obj" -o "$work/strict.exr" --exposure 1 --width 32 -q --strict 2>"$work/stderr"; then
  fail "--strict with a warning succeeded"
else
  grep -q "strict: 1 warning(s), the first: --exposure has no effect" "$work/stderr" && pass || fail "--strict said: $(cat "$work/stderr")"
  [ ! -e "$work/strict.exr" ] && pass || fail "--strict wrote its output anyway"
fi

# A real render of a bare mesh: EXR, PNG and stats appear; stats have the documented keys.
if "$bin" render "$data/meshes/bunny.obj" -o "$work/bunny.exr" --png "$work/bunny.png" --stats "$work/stats.json" \
     --width 64 --height 48 --pixel-samples 1 --quiet >"$work/stdout" 2>"$work/stderr"; then
  pass
  for f in bunny.exr bunny.png stats.json; do [ -s "$work/$f" ] && pass || fail "render did not write $f"; done
  for key in visibility_tests camera_rays triangles width height integrator seconds load build render output \
             output_parts load_parts parse checks transfer prepare bvh_quality \
             ns_per_visibility_test occlusion_queries lane_occupancy pixel_samples supersampled_pixels \
             extra_shaded_points; do
    grep -q "\"$key\"" "$work/stats.json" && pass || fail "stats.json lacks $key"
  done
  grep -q '"camera_rays": 3072' "$work/stats.json" && pass || fail "stats.json camera_rays is not 64*48"
  [ ! -s "$work/stdout" ] && pass || fail "render --quiet printed: $(cat "$work/stdout")"
else
  fail "render of bunny.obj failed: $(cat "$work/stderr")"
fi
"$bin" render "$data/meshes/bunny.obj" -o "$work/line.exr" --light linear --width 32 --height 24 --light-samples 4 -q \
  && pass || fail "render --light linear"
# The rig's light turns with the orbit by default: --light-from fixed keeps it, and so renders
# another picture of the same orbit; a bad value is a usage error that names the option.
"$bin" render "$data/meshes/bunny.obj" -o "$work/from_camera.exr" --orbit 150,20 --width 48 \
  --pixel-samples 1 -q && "$bin" render "$data/meshes/bunny.obj" -o "$work/from_fixed.exr" \
  --orbit 150,20 --light-from fixed --width 48 --pixel-samples 1 -q \
  && ! cmp -s "$work/from_camera.exr" "$work/from_fixed.exr" && pass \
  || fail "--light-from fixed made the same picture as the default"
"$bin" render "$data/meshes/bunny.obj" -o "$work/x.exr" --light-from above -q 2>"$work/err"
[ $? -eq 2 ] && grep -q -- "--light-from must be camera or fixed" "$work/err" && pass \
  || fail "--light-from above: $(cat "$work/err")"

# Camera options: each changes the picture of a bare mesh and of a JSON scene.
for input in "$data/meshes/bunny.obj" "$data/scenes/default.json"; do
  "$bin" render "$input" -o "$work/cam0.exr" --width 48 --pixel-samples 1 -q
  for opt in "--orbit 120,30" "--fov 20" "--fit 2" "--distance 3"; do
    # shellcheck disable=SC2086
    "$bin" render "$input" -o "$work/cam1.exr" --width 48 --pixel-samples 1 -q $opt \
      && ! cmp -s "$work/cam0.exr" "$work/cam1.exr" && pass || fail "render $(basename "$input") $opt made the same picture"
  done
done

# The sky: the bare-mesh rig's is dim and on, --sky 0 turns it off, --sky lights a JSON scene.
"$bin" render "$data/meshes/bunny.obj" -o "$work/sky.exr" --width 32 -q --stats "$work/sky.json"
"$bin" render "$data/meshes/bunny.obj" -o "$work/nosky.exr" --width 32 -q --sky 0 --stats "$work/nosky.json"
sky_tests=$(grep -o '"visibility_tests": [0-9]*' "$work/sky.json" | grep -o '[0-9]*$')
nosky_tests=$(grep -o '"visibility_tests": [0-9]*' "$work/nosky.json" | grep -o '[0-9]*$')
[ "$nosky_tests" -lt "$sky_tests" ] && pass || fail "--sky 0 did not turn the rig's sky off ($nosky_tests vs $sky_tests tests)"
"$bin" render "$data/scenes/default.json" -o "$work/noskyjson.exr" --width 32 -q
"$bin" render "$data/scenes/default.json" -o "$work/skyjson.exr" --width 32 -q --sky 0.5,0.6,0.7 \
  && ! cmp -s "$work/skyjson.exr" "$work/noskyjson.exr" && pass || fail "--sky on a JSON scene"
python3 "$(dirname "$0")/make_exr.py" "$work/skymap.exr" 32 16 0.2 0.4 1.0
"$bin" render "$data/meshes/bunny.obj" -o "$work/mapped.exr" --width 32 -q --sky-map "$work/skymap.exr" \
  && ! cmp -s "$work/mapped.exr" "$work/sky.exr" && pass || fail "--sky-map"
expect_failure "missing sky map" "nomap.exr" render "$data/meshes/bunny.obj" -o "$work/out.exr" --sky-map "$work/nomap.exr"
"$bin" render "$data/scenes/default.json" -o "$work/rings.exr" --width 32 --sky-rings 4 >/dev/null 2>"$work/stderr"
grep -q "warning: --sky-rings has no effect: the scene has no sky" "$work/stderr" && pass \
  || fail "--sky-rings without a sky is not said: $(cat "$work/stderr")"

# Sequences: --frames of a turntable, each frame's outputs named by its number.
mkdir -p "$work/seq"
"$bin" render "$data/meshes/bunny.obj" -o "$work/seq/f_###.exr" --png "$work/seq/f_###.png" --turntable 4 \
  --frames 1:3 --width 32 -q && [ -s "$work/seq/f_001.exr" ] && [ -s "$work/seq/f_003.png" ] \
  && [ ! -e "$work/seq/f_000.exr" ] && pass || fail "--frames 1:3: $(ls "$work/seq")"
! cmp -s "$work/seq/f_001.exr" "$work/seq/f_002.exr" && pass || fail "turntable frames are the same picture"
"$bin" render "$data/scenes/default.json" -o "$work/seq/s_#.exr" --frames 0:1 --width 16 >/dev/null 2>"$work/stderr"
grep -q "warning: --frames: the scene has no camera path" "$work/stderr" && pass || fail "--frames without a path is not said"
# Batches: several inputs, outputs named by {stem}; a failing one is said and the others written.
mkdir -p "$work/batch"
printf 'v 0 0 0\nf 1 2 3\n' >"$work/broken.obj"
if "$bin" render "$data/meshes/bunny.obj" "$work/broken.obj" "$data/meshes/teapot.obj" -o "$work/batch/{stem}.exr" \
     --width 32 -q 2>"$work/stderr"; then
  fail "a batch with a broken input exited 0"
else
  grep -q "broken.obj: the file declares" "$work/stderr" && grep -q "1 of 3 inputs failed" "$work/stderr" && pass \
    || fail "batch failure: $(cat "$work/stderr")"
  [ -s "$work/batch/bunny.exr" ] && [ -s "$work/batch/teapot.exr" ] && [ ! -e "$work/batch/broken.exr" ] && pass \
    || fail "batch outputs: $(ls "$work/batch")"
fi

# Bad input
expect_failure "missing scene" "no such file" render "$work/none.json" -o "$work/out.exr" --png "$work/out.png"
printf '{ "camera": ' >"$work/broken.json"
expect_failure "malformed JSON" "broken.json: line 1" render "$work/broken.json" -o "$work/out.exr" --png "$work/out.png"
sed 's/"rect"/"sphere"/' "$data/scenes/default.json" >"$work/sphere.json"
sed -i "s#\.\./meshes/#$data/meshes/#g" "$work/sphere.json"
expect_failure "unknown light type" "/lights/0/type: unknown light type 'sphere'" render "$work/sphere.json" -o "$work/out.exr" --png "$work/out.png"
expect_failure "zero resolution" "--width must be in [1, 16384], not 0" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --width 0 --height 48
expect_failure "absurd resolution" "--width must be in [1, 16384], not 100000" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --width 100000
expect_failure "a typo in an option" "unrecognised option '--widht' (did you mean --width?)" render "$data/meshes/bunny.obj" -o "$work/out.exr" --widht 16
expect_failure "a typo in a short option" "(did you mean --png?)" render "$data/meshes/bunny.obj" -o "$work/out.exr" --pgn "$work/out.png"
"$bin" render "$data/meshes/bunny.obj" -o "$work/upz.exr" --up Z --width 16 -q && pass || fail "--up Z (upper case) is refused"
mkdir -p "$work/data/scenes/bench"
printf '{"camera": {"position": [0, 2, 6], "look_at": [0, 0, 0]}, "meshes": [{"file": "../../../bench/assets/none.ply"}], "lights": [{"type": "rect", "corner": [0, 5, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": [1, 1, 1]}]}\n' >"$work/data/scenes/bench/x.json"
expect_failure "a bench scene without its meshes" "bench/fetch-assets downloads them" render "$work/data/scenes/bench/x.json" -o "$work/out.exr"
# Alpha as asked, and the same in render --png and color (the top-left pixel is background).
here=$(cd "$(dirname "$0")" && pwd)
"$bin" render "$data/scenes/default.json" -o "$work/al.exr" --png "$work/al.png" --width 32 -q \
  && "$bin" color "$work/al.exr" "$work/al-color.png" --display sRGB -q \
  && "$bin" render "$data/scenes/default.json" -o "$work/al.exr" --png "$work/alk.png" --width 32 -q --alpha keep \
  && "$bin" color "$work/al.exr" "$work/alk-color.png" --display sRGB -q --alpha keep || fail "--alpha renders"
px() { python3 "$here/png_pixel.py" "$1"; }
# Flattened: an opaque RGB PNG (three values), the same from both.
[ "$(px "$work/al.png")" = "$(px "$work/al-color.png")" ] && [ "$(px "$work/al.png" | wc -w)" = 3 ] \
  && pass || fail "--alpha flatten differs: render $(px "$work/al.png"), color $(px "$work/al-color.png")"
[ "$(px "$work/alk.png")" = "$(px "$work/alk-color.png")" ] && [ "$(px "$work/alk.png" | cut -d' ' -f4)" = 0 ] \
  && pass || fail "--alpha keep differs: render $(px "$work/alk.png"), color $(px "$work/alk-color.png")"
expect_failure "a bad --alpha" "--alpha must be flatten or keep" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --alpha none
# A budget out of reach at the coarsest setting is known after one trial, and rendered there.
"$bin" render "$data/scenes/bench/office.json" -o "$work/office.exr" --width 96 --budget 2 --stats "$work/office.json" -q 2>/dev/null \
  && python3 -c "import json, sys; s = json.load(open(sys.argv[1])); p = s['pilot']
sys.exit(0 if len(p['trials']) == 1 and 'out of reach' in ' '.join(s['warnings']) else 1)" "$work/office.json" \
  && pass || fail "a budget out of reach took more than one trial: $(head -c 400 "$work/office.json")"
expect_failure "bad view" "unknown view 'Nope'" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --view Nope
expect_failure "bad config" "nonexistent.ocio" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --config "$work/nonexistent.ocio"
expect_failure "bad orbit" "--orbit must be AZIMUTH,ELEVATION" render "$data/meshes/bunny.obj" -o "$work/out.exr" --orbit 30
expect_failure "orbit overhead" "--orbit must be AZIMUTH,ELEVATION" render "$data/meshes/bunny.obj" -o "$work/out.exr" --orbit 0,90
expect_failure "bad frames" "--frames must be A:B or A:B:STEP" render "$data/meshes/bunny.obj" -o "$work/out.exr" --frames 3:1
expect_failure "frames without #" "every output names its frame with a run of #" render "$data/meshes/bunny.obj" -o "$work/out.exr" --frames 0:2
expect_failure "batch without {stem}" "every output names its input with {stem}" render "$data/meshes/bunny.obj" "$data/meshes/teapot.obj" -o "$work/out.exr"
expect_failure "bad sky" "--sky must be a radiance L or R,G,B" render "$data/meshes/bunny.obj" -o "$work/out.exr" --sky -1
expect_failure "bad fov" "--fov must be in [0.1, 179], not 180" render "$data/meshes/bunny.obj" -o "$work/out.exr" --fov 180
expect_failure "bad integrator" "unknown integrator 'magic'" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --integrator magic
expect_failure "bad spp" "--spp: value 0 out of range [1, 1048576]" render "$data/meshes/bunny.obj" -o "$work/out.exr" --png "$work/out.png" --spp 0
expect_failure "no output" "no output given" render "$data/meshes/bunny.obj"
expect_failure "output neither exr nor an image" "-o must name an .exr file or a display image" render "$data/meshes/bunny.obj" -o "$work/out.txt"
expect_failure "two display images" "give one of them" render "$data/meshes/bunny.obj" -o "$work/out.png" --png "$work/b.png"
expect_failure "16-bit JPEG" "a JPEG holds 8 bits" render "$data/meshes/bunny.obj" -o "$work/out.jpg" --bit-depth 16
expect_failure "color to a 16-bit JPEG" "a JPEG output holds 8 bits" color "$work/al.exr" "$work/out.jpg" --bit-depth 16
# Every display format from -o (alone, no EXR), from --png beside the EXR, and from color: the
# file is of its kind (its magic bytes), 16 bits where asked; -o x.png is --png's image.
magic() { head -c "$2" "$1" | od -An -tx1 | tr -d ' \n'; }
"$bin" render "$data/scenes/default.json" -o "$work/fmt.exr" --png "$work/fmt-beside.png" --width 48 -q \
  && "$bin" render "$data/scenes/default.json" -o "$work/fmt-alone.png" --width 48 -q \
  && cmp -s "$work/fmt-beside.png" "$work/fmt-alone.png" && [ ! -e "$work/fmt-alone.exr" ] && pass \
  || fail "-o x.png differs from --png x.png"
for f in png:89504e47 tif:49492a00 jpg:ffd8ff hdr:233f5241; do
  ext=${f%%:*} want=${f#*:}
  "$bin" render "$data/scenes/default.json" -o "$work/fmt.$ext" --width 48 -q \
    && [ "$(magic "$work/fmt.$ext" $((${#want} / 2)))" = "$want" ] && pass || fail "render -o x.$ext"
  "$bin" color "$work/fmt.exr" "$work/fmt-color.$ext" -q \
    && [ "$(magic "$work/fmt-color.$ext" $((${#want} / 2)))" = "$want" ] && pass || fail "color to x.$ext"
done
"$bin" render "$data/scenes/default.json" -o "$work/fmt16.png" --bit-depth 16 --width 48 -q \
  && [ "$(od -An -tu1 -j24 -N1 "$work/fmt16.png" | tr -d ' ')" = 16 ] && pass || fail "a 16-bit PNG"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 99\n' >"$work/bad.obj"
expect_failure "dropped face" "declares 2 faces" render "$work/bad.obj" -o "$work/out.exr" --png "$work/out.png"
expect_failure "unknown option" "unrecognised option" render "$data/meshes/bunny.obj" -o "$work/out.exr" --frobnicate

# --- penumbra color ------------------------------------------------------------------------
"$bin" render "$data/meshes/bunny.obj" -o "$work/h.exr" --png "$work/look.png" --look "Plus One Stop" \
  --half --width 32 --height 24 --spp 4 -q >/dev/null 2>&1 && pass || fail "render --look"
grep -aq "penumbra:view" "$work/look.png" && grep -aq "Plus One Stop" "$work/look.png" && pass \
  || fail "render's PNG does not record its view and look"
exrheader "$work/h.exr" | grep -q "chromaticities" && pass || fail "render's EXR has no chromaticities"
"$bin" color --list | grep -q "ACES 1.0 - SDR Video" && pass || fail "color --list"
"$bin" color --help | grep -q -- "--look" && pass || fail "color --help"
if "$bin" color "$work/h.exr" "$work/acescg.exr" --to ACEScg -q; then
  hdr=$(exrheader "$work/acescg.exr")
  echo "$hdr" | grep -q "visibility.tests, 16-bit floating-point" && pass || fail "color dropped an AOV or the half type"
  echo "$hdr" | grep -q "ACEScg" && pass || fail "color EXR does not name its colour space"
  echo "$hdr" | grep -q "red   (0.71" && pass || fail "color EXR lacks ACEScg chromaticities"
else
  fail "color --to ACEScg"
fi
"$bin" color "$work/h.exr" "$work/disp.png" --display "Display P3" --view Standard -q && [ -s "$work/disp.png" ] \
  && pass || fail "color EXR -> PNG through a display"
"$bin" color "$work/disp.png" "$work/back.exr" --to ACEScg -q && pass || fail "color PNG -> EXR"
"$bin" color "$work/h.exr" "$work/float.exr" --float -q && exrheader "$work/float.exr" | grep -q "R, 32-bit floating-point" \
  && pass || fail "color --float"
expect_failure "color: unknown colour space" "unknown colour space 'Bogus' (choices:" color "$work/h.exr" "$work/out.exr" --to Bogus
expect_failure "color: unknown look" "unknown look 'Nope'" color "$work/h.exr" "$work/out.exr" --look Nope
expect_failure "color: missing input" "no_such.exr" color "$work/no_such.exr" "$work/out.exr"
head -c 300 "$work/h.exr" >"$work/truncated.exr"
expect_failure "color: truncated EXR" "truncated.exr" color "$work/truncated.exr" "$work/out.exr"
expect_failure "color: both targets" "alternatives" color "$work/h.exr" "$work/out.exr" --to ACEScg --view Raw

# --- penumbra convert and info -------------------------------------------------------------
# expect_untouched NAME MESSAGE FILE ARGS...: non-zero exit, message, FILE keeps its contents.
expect_untouched() {
  local name=$1 message=$2 file=$3
  shift 3
  printf 'good' >"$file"
  "$bin" "$@" >"$work/stdout" 2>"$work/stderr" && { fail "$name: exit code 0"; return; }
  grep -qF -- "$message" "$work/stderr" || { fail "$name: stderr lacks '$message':"; cat "$work/stderr"; return; }
  [ "$(cat "$file")" = good ] || { fail "$name: $file was overwritten"; return; }
  ls -a "$work" | grep -q '\.tmp-' && { fail "$name: temporary file left behind"; return; }
  pass
}
"$bin" convert "$data/meshes/bunny.obj" "$work/bunny.ply" | grep -q "1839 vertices, 3674 faces" && pass \
  || fail "convert summary line"
"$bin" convert "$work/bunny.ply" "$work/bunny_ascii.ply" --ascii -q && head -c 200 "$work/bunny_ascii.ply" | grep -q "format ascii" \
  && pass || fail "convert --ascii"
"$bin" convert "$work/bunny.ply" "$work/bunny.stl" --recompute-normals | grep -q "dropped (.stl has no vertex normals)" \
  && pass || fail "convert says STL drops normals"
head -c 2000 "$work/bunny_ascii.ply" >"$work/truncated.ply"
expect_untouched "convert: truncated PLY" "truncated.ply" "$work/keep.obj" convert "$work/truncated.ply" "$work/keep.obj"
expect_untouched "convert: unknown format" "unknown mesh format" "$work/keep.obj" convert "$work/bunny.ply" "$work/keep.xyz"
expect_untouched "convert: encoding of OBJ" "apply to PLY and STL only" "$work/keep.obj" convert "$work/bunny.ply" "$work/keep.obj" --binary
"$bin" info --json "$work/bunny.ply" >"$work/info.json" && pass || fail "info --json"
for key in '"format": "ply"' '"vertices": 1839' '"faces": 3674' '"bounds"' '"boundary_edges"' '"non_manifold_vertices"'; do
  grep -q "$key" "$work/info.json" && pass || fail "info --json lacks $key"
done
"$bin" info "$data/scenes/default.json" | grep -q "9996 triangles, 1 lights" && pass || fail "info of a scene"
"$bin" info "$data/scenes/bench/glossy-teapot-rect.json" | grep -q "material floor: albedo \[0.35 0.35 0.38\], specular 0.04, metallic 0, roughness 0.3" \
  && "$bin" info --json "$data/scenes/bench/glossy-teapot-rect.json" | grep -q "\"metallic\": 1.0" \
  && pass || fail "info lists the materials and their lobes"
"$bin" info "$work/truncated.ply" >/dev/null 2>"$work/stderr" && fail "info of a truncated file exits 0" \
  || { grep -q "truncated.ply" "$work/stderr" && pass || fail "info error does not name the file"; }

# --- signals: SIGINT/SIGTERM stop a render promptly, exit 130, and leave old outputs alone ---
for sig in INT TERM; do
  printf 'good' >"$work/keep.exr"
  printf 'good' >"$work/keep.png"
  "$bin" render "$data/meshes/bunny.obj" -o "$work/keep.exr" --png "$work/keep.png" --integrator brute \
    --spp 50000 --width 256 --height 256 -q >/dev/null 2>"$work/stderr" &
  pid=$!
  sleep 1.5
  start=$(($(date +%s%N) / 1000000))
  kill -$sig $pid
  wait $pid
  rc=$?
  took=$(($(date +%s%N) / 1000000 - start))
  [ $rc -eq 130 ] && pass || fail "SIG$sig: exit code $rc, not 130"
  [ "$(cat "$work/keep.exr")" = good ] && [ "$(cat "$work/keep.png")" = good ] && pass \
    || fail "SIG$sig: an existing output was touched"
  ls -a "$work" | grep -q '\.tmp-' && fail "SIG$sig: temporary file left behind" || pass
  [ $took -lt 5000 ] && pass || fail "SIG$sig: took ${took} ms to stop"
done

# --- plugins: a made-up format reaches render, info and convert ---------------------------
# Normals as the file gives them: per corner (Blender's cube), auto-smooth (a CAD box).
"$bin" info "$data/meshes/cube_blender.obj" | grep -q "normals: per face" && pass || fail "info: per-face normals (the Blender cube's corners agree per face)"
"$bin" info --json "$data/meshes/bunny.obj" | grep -q '"normals": "none"' && pass || fail "info --json: normals none"
"$bin" convert "$data/meshes/cube_blender.obj" "$work/cube.ply" | grep -q "24 vertices, 6 faces; polygons kept; normals kept per corner" \
  && pass || fail "convert keeps per-corner normals by splitting vertices"
"$bin" render "$data/meshes/cube_blender.obj" --up z -o "$work/cube_obj.exr" --width 48 -q --specular 0 \
  && "$bin" render "$work/cube.ply" --up z -o "$work/cube_ply.exr" --width 48 -q \
  && "$bin" compare "$work/cube_obj.exr" "$work/cube_ply.exr" --json | grep -q '"rmse":0.0[,}]' \
  && pass || fail "the converted cube renders as the OBJ does"
"$bin" render "$data/meshes/cube_blender.obj" --up z -o "$work/cube_flat.exr" --width 48 -q --flat --specular 0 \
  && "$bin" compare "$work/cube_obj.exr" "$work/cube_flat.exr" --json | grep -q '"relmse":[0-9.]*e-0[5-9]' \
  && pass || fail "--flat renders the cube as its file's corner normals do"
"$bin" render "$data/meshes/bunny.obj" -o "$work/crease.exr" --width 48 -q --smooth-angle 20 \
  && "$bin" render "$data/meshes/bunny.obj" -o "$work/smooth.exr" --width 48 -q \
  && ! "$bin" compare "$work/crease.exr" "$work/smooth.exr" --json | grep -q '"rmse":0.0[,}]' \
  && pass || fail "--smooth-angle creases the bunny"
mkdir -p "$work/tf" && cp "$data/meshes/cube_blender.obj" "$work/tf/" \
  && { cat "$data/meshes/cube_blender.mtl"; echo "Tf 1 1 1"; } > "$work/tf/cube_blender.mtl"
expect_failure "render: --strict refuses what a material library holds that is not rendered" "cube_blender.mtl: not rendered (Penumbra's materials are diffuse, glossy and mirror): Tf" render "$work/tf/cube_blender.obj" -o "$work/out.exr" --strict
expect_failure "render: --smooth-angle out of range" "--smooth-angle must be in [0, 180]" render "$data/meshes/bunny.obj" -o "$work/out.exr" --smooth-angle 200
expect_failure "render: --smooth-angle with --flat" "alternatives" render "$data/meshes/bunny.obj" -o "$work/out.exr" --smooth-angle 10 --flat

if [ -n "$plugin" ]; then
  printf 'v 0 0 0\nv 1 0 0\nv 0 0 -1\nv 0.3 1 -0.3\nt 0 2 1\nt 0 1 3\nt 1 2 3\nt 2 0 3\n' >"$work/tet.tri"
  "$bin" info "$work/tet.tri" >/dev/null 2>&1 && fail "a .tri file without the plugin is accepted" || pass
  export PENUMBRA_PLUGIN_PATH=$plugin
  "$bin" render "$work/tet.tri" -o "$work/tet.exr" --width 32 --height 24 -q >/dev/null && pass || fail "render through a plugin"
  "$bin" info --json "$work/tet.tri" | grep -q '"faces": 4' && pass || fail "info through a plugin"
  "$bin" convert "$work/tet.tri" "$work/tet.ply" -q && "$bin" info "$work/tet.ply" | grep -q "faces 4" && pass \
    || fail "convert through a plugin"
  PENUMBRA_PLUGIN_PATH=$work/nothere.so "$bin" info "$work/tet.ply" >/dev/null 2>"$work/stderr" && fail "a missing plugin is ignored" \
    || { grep -q "nothere.so: plugin not found" "$work/stderr" && pass || fail "missing plugin message"; }
  PENUMBRA_PLUGIN_PATH=$work/tet.ply "$bin" info "$work/tet.ply" >/dev/null 2>"$work/stderr" && fail "a non-plugin is loaded" \
    || { grep -q "cannot load plugin" "$work/stderr" && pass || fail "non-plugin message"; }
  unset PENUMBRA_PLUGIN_PATH
fi

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
