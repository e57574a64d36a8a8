#!/usr/bin/env bash
# The cases of docs/RELIABILITY.md ("Files, signals and special files"), end to end: each one
# named by its row there. A case fails when the command ends well where it must fail, fails with
# a message that does not say what is wrong, or touches a file it must leave alone.
# usage: reliability_test.sh PENUMBRA_BINARY DATA_DIR
set -u
bin=$1
data=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
passes=0
pass() { passes=$((passes + 1)); }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
bunny=$data/meshes/bunny.obj
small=(--width 16 --height 16 -q)
now_ms() { echo $(($(date +%s%N) / 1000000)); }
# interrupt PID DELAY: SIGINT to PID after DELAY seconds; sets rc (its exit code) and took (ms
# from the signal to its end).
interrupt() {
  sleep "$2"
  local start
  start=$(now_ms)
  kill -INT "$1"
  wait "$1"
  rc=$?
  took=$(($(now_ms) - start))
}

# refused NAME MESSAGE ARGS...: a non-zero exit, MESSAGE on stderr, keep.* untouched, no temporary.
refused() {
  local name=$1 message=$2
  shift 2
  printf 'good' >keep.exr
  printf 'good' >keep.png
  timeout -k 5 20 "$bin" "$@" >stdout 2>stderr  # a hang is a failure, not a stuck test
  local rc=$?
  [ $rc -ne 0 ] || { fail "$name: exit code 0"; return; }
  grep -qF -- "$message" stderr || { fail "$name: stderr lacks '$message': $(cat stderr)"; return; }
  [ "$(cat keep.exr)$(cat keep.png)" = goodgood ] || { fail "$name: an existing output was replaced"; return; }
  ls -a | grep -q 'penumbra-tmp-\|\.tmp-' && { fail "$name: temporary file left behind"; return; }
  pass
}

# --- outputs as one set -------------------------------------------------------------------
refused "O1 bad PNG directory" "nodir/x.png: directory 'nodir' does not exist" \
  render "$bunny" -o keep.exr --png nodir/x.png "${small[@]}"
mkdir -p somedir
refused "O2 stats is a directory" "somedir: is a directory" render "$bunny" -o keep.exr --png keep.png --stats somedir "${small[@]}"
start=$(now_ms)
refused "O3 output checked before rendering" "directory 'nodir' does not exist" \
  render "$bunny" -o nodir/out.exr --integrator brute --spp 100000 -q
[ $(($(now_ms) - start)) -lt 3000 ] && pass || fail "O3: the missing directory was found only after rendering"
cp "$bunny" victim.obj
refused "O4 stats over the input mesh" "victim.obj: is an input of this run" \
  render victim.obj -o keep.exr --stats victim.obj "${small[@]}"
cmp -s victim.obj "$bunny" && pass || fail "O4: the input mesh was changed"
ln -sf victim.obj alias.obj
refused "O4 an input by another name" "alias.obj: is an input of this run" render victim.obj -o keep.exr --stats alias.obj "${small[@]}"
"$bin" render "$bunny" -o ref.exr "${small[@]}" >/dev/null || fail "O5 setup render"
cp ref.exr ref.before
refused "O5 heatmap must be a PNG" "--heatmap writes a PNG" compare ref.exr ref.exr --heatmap ref.exr
cmp -s ref.exr ref.before && pass || fail "O5: the reference was changed"
refused "O6 convert in place" "victim.obj: is an input of this run" convert victim.obj victim.obj
refused "O7 two outputs, one file" "is also given as output" render "$bunny" -o keep.exr --stats keep.exr "${small[@]}"

# --- what an output path is ---------------------------------------------------------------
printf 'good' >private.exr && chmod 600 private.exr
"$bin" render "$bunny" -o private.exr "${small[@]}" >/dev/null
[ "$(stat -c %a private.exr)" = 600 ] && pass || fail "T1: mode 0600 came back $(stat -c %a private.exr)"
ln -sf private.exr link.exr
"$bin" render "$bunny" -o link.exr "${small[@]}" >/dev/null
[ -L link.exr ] && [ "$(stat -c %s private.exr)" -gt 100 ] && pass || fail "T2: the symlink was replaced"
ln -sf missing-target.exr dangling.exr
"$bin" render "$bunny" -o dangling.exr "${small[@]}" >/dev/null
[ -L dangling.exr ] && [ -s missing-target.exr ] && pass || fail "T2: a dangling link was not written through"
printf 'good' >one.exr && ln -f one.exr two.exr
"$bin" render "$bunny" -o two.exr "${small[@]}" >/dev/null
[ "$(stat -c %h one.exr)" = 2 ] && cmp -s one.exr two.exr && [ "$(stat -c %s one.exr)" -gt 100 ] && pass \
  || fail "T3: the hard link was broken"
mkfifo out.json
(timeout 10 head -c 40 out.json >fifo.read) &
reader=$!
"$bin" render "$bunny" -o keep.exr --stats out.json "${small[@]}" >/dev/null
wait $reader
[ -p out.json ] && grep -q '{' fifo.read && pass || fail "T4: the FIFO was replaced or not written"
"$bin" render "$bunny" -o keep.exr --png - --width 16 --height 16 >stdout.png 2>stderr
head -c 8 stdout.png | od -An -c | grep -q 'P   N   G' && pass || fail "T5: --png - did not write a PNG to stdout"
grep -q "wrote keep.exr" stderr && pass || fail "T5: 'wrote' lines must go to stderr when stdout is an output"
"$bin" render "$bunny" -o keep.exr --stats - "${small[@]}" 2>/dev/null | grep -q '"visibility_tests"' && pass \
  || fail "T5: --stats - did not write the stats to stdout"
if [ "$(id -u)" = 0 ]; then
  mknod full c 1 7  # a private /dev/full
  refused "T6 a full device" "full: cannot write: No space left on device" \
    render "$bunny" -o keep.exr --stats full "${small[@]}"
  [ -c full ] && pass || fail "T6: the character device was replaced"
  mknod zero c 1 5  # a private /dev/zero, as a scene
  ln -sf zero zero.json
  refused "I3 a device as a scene" "not a regular file (a character device)" render zero.json -o keep.exr "${small[@]}"
fi
name=$(printf 'n%.0s' $(seq 1 251))
"$bin" render "$bunny" -o "$name.exr" "${small[@]}" >/dev/null && [ -s "$name.exr" ] && pass \
  || fail "T7: a 255-byte name cannot be written"
refused "T7 a name too long" "longer than the file system allows" render "$bunny" -o "${name}xx.exr" "${small[@]}"
ln -sf loop-b.exr loop-a.exr && ln -sf loop-a.exr loop-b.exr
refused "T8 a symlink loop" "symbolic link loop" render "$bunny" -o loop-a.exr "${small[@]}"
ln -sf loop-b.json loop-a.json && ln -sf loop-a.json loop-b.json
refused "T8 a symlink loop as input" "symbolic link loop" render loop-a.json -o keep.exr "${small[@]}"

# --- inputs that would block or never end -------------------------------------------------
mkfifo scene.json image.exr config.ocio
start=$(now_ms)
refused "I1 a FIFO scene" "scene.json: not a regular file (a FIFO)" render scene.json -o keep.exr
refused "I1 a FIFO image to color" "image.exr: not a regular file (a FIFO)" color image.exr keep.exr --to ACEScg
refused "I1 a FIFO image to compare" "image.exr: not a regular file (a FIFO)" compare image.exr ref.exr
refused "I1 a FIFO OCIO config" "config.ocio: not a regular file (a FIFO)" \
  color ref.exr keep.exr --config config.ocio --to ACEScg
[ $(($(now_ms) - start)) -lt 10000 ] && pass || fail "I1: the FIFO inputs took too long"

# --- memory -------------------------------------------------------------------------------
# (Not under AddressSanitizer, which cannot start under an address-space limit: its shadow
# memory alone is terabytes of address space.)
if ! ldd "$bin" 2>/dev/null | grep -q libasan; then
  (
    ulimit -v 3000000
    refused "M1 a frame beyond RLIMIT_AS" "this process may use (RLIMIT_AS)" \
      render "$bunny" -o keep.exr --width 16384 --height 16384 -q
  )
fi
python3 - ref.exr huge.exr <<'EOF'
import struct, sys
b = bytearray(open(sys.argv[1], 'rb').read())
for key in (b'dataWindow\0box2i\0', b'displayWindow\0box2i\0'):
    i = b.index(key) + len(key) + 4
    b[i:i + 16] = struct.pack('<4i', 0, 0, 15999, 15999)
open(sys.argv[2], 'wb').write(b)
EOF
refused "M2 an EXR claiming 16000x16000" "data window of 7 channels cannot be held in a file of" color huge.exr keep.exr --to ACEScg
refused "M2 the same to compare" "cannot be held in a file of" compare huge.exr ref.exr
python3 - <<'EOF2'
import struct, zlib
def chunk(kind, data):
    return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
png = (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', 60000, 60000, 8, 6, 0, 0, 0)) +
       chunk(b'IDAT', zlib.compress(b'\0' * 100)) + chunk(b'IEND', b''))
open('huge.png', 'wb').write(png)
EOF2
refused "M3 a PNG claiming 60000x60000" "60000x60000 pixels cannot be held in a file of" color huge.png keep.png --display sRGB

# --- numbers -----------------------------------------------------------------------------
printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e39 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' >big.stl
refused "N1 an ascii STL vertex beyond float" "beyond +-1e17" render big.stl -o keep.exr "${small[@]}"
printf 'v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n' >big.obj
refused "N2 an OBJ vertex beyond float" "big.obj: line 2: vertex coordinate 1e+39 is beyond" render big.obj -o keep.exr "${small[@]}"
sed "s#\.\./meshes/#$data/meshes/#g" "$data/scenes/default.json" >scene-ok.json
sed 's/"position": \[6, 12, 30\]/"position": [1e39, 12, 30]/' scene-ok.json >camera.json
refused "N3 a camera beyond float" "camera.json: /camera/position/0: value 1e+39 does not fit" render camera.json -o keep.exr "${small[@]}"
sed 's/"fov": 35,/"fov": 35, "fov": 170,/' scene-ok.json >dup.json
refused "N4 a duplicate key" "dup.json: /camera/fov: duplicate key 'fov'" render dup.json -o keep.exr "${small[@]}"
for bad in "--seed=-1" "--threads=-1" "--threads=10000" "--width=0" "--spp=0" "--exr-compression=lzma" \
           "--bvh-quality=best" "--exposure=nan" "--exposure=100" "--up=w"; do
  "$bin" render "$bunny" -o keep.exr --height 16 -q "$bad" >/dev/null 2>stderr
  rc=$?
  [ $rc -eq 2 ] && pass || fail "N5 $bad exits $rc, not 2 (a bad option value): $(cat stderr)"
done

# --- valid files read --------------------------------------------------------------------
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2 6 0 0 1 0 0 1\n3 1 3 2 6 1 0 1 1 0 1\n' >texcoord.ply
"$bin" info texcoord.ply 2>stderr | grep -q "faces 2 (2 triangles)" && pass || fail "V1: a PLY with per-face texcoord lists: $(cat stderr)"
python3 - <<'EOF2'
import struct
b = b'ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n'
for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)]: b += struct.pack('<3f', *v)
for f, t in [((0, 1, 2), (0, 0, 1, 0, 0, 1)), ((1, 3, 2), (1, 0, 1, 1, 0, 1))]:
    b += struct.pack('<B3i', 3, *f) + struct.pack('<B6f', 6, *t)
open('texcoord-binary.ply', 'wb').write(b)
EOF2
"$bin" info texcoord-binary.ply 2>stderr | grep -q "faces 2 (2 triangles)" && pass || fail "V1: the same, binary: $(cat stderr)"
printf 'OFF\n# made by hand\n4 2 0 # counts\n# the vertices\n0 0 0\n1 0 0 # inline\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n' >comments.off
"$bin" info comments.off 2>stderr | grep -q "faces 2 (2 triangles)" && pass || fail "V2: an OFF with comments: $(cat stderr)"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 4\nf 2 4 3\n' >degenerate.obj
"$bin" info degenerate.obj 2>stderr | grep -q "degenerate faces 1" && pass || fail "V3: info of a file with a degenerate face: $(cat stderr)"
"$bin" render degenerate.obj -o keep.exr --width 16 --height 16 2>stderr >/dev/null && grep -q "warning: .*skipped 1 degenerate face" stderr \
  && pass || fail "V3: render of a file with a degenerate face: $(cat stderr)"

# --- faithful conversion -----------------------------------------------------------------
awk '/^v /{printf "v %.9g %.9g %.9g\n", $2*1e-6, $3*1e-6, $4*1e-6; next} {print}' "$bunny" >tiny.obj
"$bin" convert tiny.obj tiny-out.obj -q && "$bin" info tiny-out.obj 2>stderr | grep -q "faces 3674 .*" \
  && "$bin" info tiny-out.obj | grep -q "degenerate faces 0" && pass || fail "F1: a 1e-6 bunny loses faces through OBJ: $("$bin" info tiny-out.obj 2>&1 | head -3)"
printf 'mtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl red\nf 1/1 2/2 3/3\n' >uv.obj
"$bin" convert uv.obj uv.ply >stdout 2>&1 && grep -q "kept: texture coordinates" stdout \
  && grep -q "not kept: groups and objects (g, o), materials (mtllib, usemtl)" stdout && pass \
  || fail "F2: convert does not say what it kept and lost: $(cat stdout)"
"$bin" convert uv.obj uv.stl >stdout 2>&1 && grep -q "texture coordinates (.stl has none)" stdout && pass \
  || fail "F2: convert to STL does not say texture coordinates are lost: $(cat stdout)"
"$bin" convert "$data/meshes/teapot.obj" teapot.stl >stdout 2>&1 && faces=$("$bin" info teapot.stl | sed -n 's/.*faces \([0-9]*\).*/\1/p' | head -1) \
  && grep -q "$((faces * 3)) vertices, $faces faces" stdout && pass || fail "F3: convert's counts are not the file's: $(cat stdout)"

# --- compare: a verdict, with idiff's exit codes ------------------------------------------
make_exr() { python3 "$here/make_exr.py" "$@"; }
make_exr nan.exr 8 8 nan nan nan && make_exr grey.exr 8 8 0.5 0.5 0.5 && make_exr lighter.exr 8 8 0.6 0.5 0.5
compare_exit() {  # compare_exit NAME CODE ARGS...
  local name=$1 code=$2
  shift 2
  "$bin" compare "$@" >stdout 2>stderr
  local rc=$?
  [ $rc -eq "$code" ] && pass || fail "$name: compare exits $rc, not $code: $(cat stdout stderr)"
}
compare_exit "C1 an all-NaN test fails" 2 nan.exr grey.exr
grep -q "64 pixels of the test are NaN or infinite" stdout && pass || fail "C1: the NaN pixels are not reported"
compare_exit "C1 an all-NaN reference fails" 2 grey.exr nan.exr
grep -q "no pixel is finite in both images" stdout && pass || fail "C1: 'no pixel' is not said"
compare_exit "C2 within --fail" 0 lighter.exr grey.exr --fail 0.1
compare_exit "C9 no threshold: idiff's default fails a difference" 2 lighter.exr grey.exr
grep -q "idiff's default" stdout && pass || fail "C9: the default threshold is not said: $(cat stdout)"
compare_exit "C9 no threshold: the same image passes" 0 grey.exr grey.exr
compare_exit "C2 above --warn" 1 lighter.exr grey.exr --warn 0.01 --fail 0.1
compare_exit "C2 above --fail" 2 lighter.exr grey.exr --fail 0.01
compare_exit "C2 --metric max" 2 lighter.exr grey.exr --metric max --fail 0.09
compare_exit "C3 different sizes" 3 lighter.exr ref.exr
compare_exit "C4 a missing file" 4 lighter.exr missing.exr
for bad in 0 -1 nan; do compare_exit "C5 --heatmap-max $bad" 4 lighter.exr grey.exr --heatmap-max=$bad; done
compare_exit "C5 --heatmap x.jpg" 4 lighter.exr grey.exr --heatmap x.jpg
# FLIP: a verdict on it, its report and heatmap, PNG inputs, and its options checked.
compare_exit "C7 FLIP of an image with itself passes --fail 0" 0 grey.exr grey.exr --metric flip --fail 0
compare_exit "C7 FLIP above --fail" 2 lighter.exr grey.exr --metric flip --fail 0.001
grep -q "HDR-FLIP" stdout && grep -q "penumbra FLIP" stdout && pass || fail "C7: no FLIP report: $(cat stdout)"
compare_exit "C7 LDR-FLIP, JSON" 0 lighter.exr grey.exr --flip ldr --json --fail 1
grep -q '"flip":{' stdout && grep -q '"mode":"ldr"' stdout && pass || fail "C7: no FLIP in the JSON: $(cat stdout)"
compare_exit "C7 the FLIP map" 0 lighter.exr grey.exr --metric flip --heatmap flipmap.png --fail 1
[ -s flipmap.png ] && pass || fail "C7: no FLIP heatmap"
compare_exit "C7 PNG inputs" 0 flipmap.png flipmap.png --flip ldr --fail 0
compare_exit "C8 --flip sideways" 4 lighter.exr grey.exr --flip sideways
compare_exit "C8 --ppd 0" 4 lighter.exr grey.exr --ppd 0
compare_exit "C8 --ppd with --screen-width" 4 lighter.exr grey.exr --ppd 30 --screen-width 1
compare_exit "C8 --tone-mapper with LDR" 4 lighter.exr grey.exr --flip ldr --tone-mapper aces
compare_exit "C8 --stop-exposure below --start-exposure" 4 lighter.exr grey.exr --start-exposure 2 --stop-exposure 1
compare_exit "C8 flip-penumbra without a mask" 2 lighter.exr grey.exr --metric flip-penumbra --fail 1
grep -q "no penumbra mask for --metric flip-penumbra" stdout && pass || fail "C8: the missing mask is not said: $(cat stdout)"
"$bin" render "$bunny" -o ref8.exr --width 8 --height 8 -q >/dev/null
compare_exit "C6 a mask of the wrong size" 4 ref8.exr ref8.exr --penumbra-from ref.exr
grep -q "penumbra compare: ref.exr: is 16x16, but the images are 8x8" stderr && pass \
  || fail "C6: the message does not name the mask's file: $(cat stderr)"

# --- colour metadata ---------------------------------------------------------------------
"$bin" render "$bunny" -o lin.exr --width 32 --height 24 -q >/dev/null
"$bin" color lin.exr aces.exr --to ACEScg 2>/dev/null && "$bin" color aces.exr back.exr --to "Linear Rec.709 (sRGB)" 2>stderr \
  && grep -q "input space from its penumbra:colorspace attribute" stderr && pass || fail "K1: color ignores penumbra:colorspace: $(cat stderr)"
"$bin" compare back.exr lin.exr --fail 1e-5 >/dev/null && pass || fail "K1: ACEScg and back is not the identity"
python3 - aces.exr <<'EOF2' && pass || fail "K2: ACEScg is not written with the ACES white"
import struct, sys
b = open(sys.argv[1], 'rb').read()
key = b'chromaticities\0chromaticities\0'
xy = struct.unpack('<8f', b[b.index(key) + len(key) + 4:][:32])
sys.exit(0 if abs(xy[6] - 0.32168) < 1e-4 and abs(xy[7] - 0.33767) < 1e-4 else 1)
EOF2
make_exr rgb3.exr 4 4 0.5 0.2 0.1
"$bin" color rgb3.exr rgb3.png --display sRGB 2>/dev/null && [ "$(od -An -tu1 -j25 -N1 rgb3.png | tr -d ' ')" = 2 ] && pass \
  || fail "K3: a 3-channel EXR gets an alpha channel in its PNG"
python3 - rgb3.exr framed.exr <<'EOF2'
import struct, sys
b = bytearray(open(sys.argv[1], 'rb').read())
key = b'displayWindow\0box2i\0'
i = b.index(key) + len(key) + 4
b[i:i + 16] = struct.pack('<4i', -2, -3, 9, 10)
open(sys.argv[2], 'wb').write(b)
EOF2
"$bin" color framed.exr framed-out.exr --to ACEScg 2>/dev/null
python3 - framed-out.exr <<'EOF2' && pass || fail "K5: the display window was not kept"
import struct, sys
b = open(sys.argv[1], 'rb').read()
key = b'displayWindow\0box2i\0'
i = b.index(key) + len(key) + 4
sys.exit(0 if struct.unpack('<4i', b[i:i + 16]) == (-2, -3, 9, 10) else 1)
EOF2
make_exr parts.exr 4 4 0.1 0.2 0.3 3
"$bin" color parts.exr parts-out.exr --to ACEScg 2>/dev/null
python3 - parts-out.exr <<'EOF2' && pass || fail "K4: the other parts of a multi-part EXR were dropped or changed"
import struct, sys
b = open(sys.argv[1], 'rb').read()
third = struct.pack('<f', 0.3 * 3) * 4 + struct.pack('<f', 0.2 * 3) * 4 + struct.pack('<f', 0.1 * 3) * 4
sys.exit(0 if b.count(b'chunkCount') == 3 and third in b else 1)
EOF2

# --- signals ------------------------------------------------------------------------------
# A mesh reader that never ends stands in for a slow one: convert must kill it and exit 130.
printf '#!/bin/sh\nexec sleep 60\n' >slow-reader && chmod +x slow-reader
printf 'good' >keep.obj
PENUMBRA_MESH_READER=$work/slow-reader "$bin" convert "$data/meshes/dragon_vrip_res4.ply" keep.obj -q 2>stderr &
interrupt $! 0.5
[ $rc -eq 130 ] && pass || fail "S1: convert under SIGINT exits $rc, not 130"
[ $took -lt 1000 ] && pass || fail "S1: convert took $took ms to stop"
sleep 0.2
pgrep -f "$work/slow-reader" >/dev/null && fail "S1: the reader process was left running" || pass
[ "$(cat keep.obj)" = good ] && pass || fail "S1: the output was touched"
# Cancel inside the last tiles: one tile, a very long brute-force render.
printf 'good' >keep.exr
"$bin" render "$bunny" -o keep.exr --integrator brute --spp 1048576 --width 16 --height 16 -q 2>stderr &
interrupt $! 1.5
[ $rc -eq 130 ] && pass || fail "S2: render under SIGINT in its last tile exits $rc, not 130"
[ $took -lt 1000 ] && pass || fail "S2: render took $took ms to stop"
[ "$(cat keep.exr)" = good ] && pass || fail "S2: the output was touched"

# Many lights: the estimator must look for the cancel inside a tile, not after it.
python3 - "$data" <<'EOF2'
import json, random, sys
random.seed(1)
lights = [{"type": "rect", "corner": [random.uniform(-20, 20), 20, random.uniform(-20, 20)],
           "edge_u": [0.1, 0, 0], "edge_v": [0, 0, 0.1], "radiance": [1, 1, 1]} for _ in range(50000)]
scene = {"camera": {"position": [6, 12, 30], "look_at": [0, 3.5, 0]},
         "meshes": [{"file": sys.argv[1] + "/meshes/bunny.obj"},
                    {"quad": {"corner": [-40, 0, -40], "edge_u": [0, 0, 80], "edge_v": [80, 0, 0]}}],
         "lights": lights}
json.dump(scene, open("lights.json", "w"))
EOF2
"$bin" render lights.json -o keep.exr --width 48 --height 48 -q 2>stderr &
interrupt $! 3
[ $rc -eq 130 ] && pass || fail "S3: a render with 50,000 lights under SIGINT exits $rc, not 130"
[ $took -lt 1000 ] && pass || fail "S3: a render with 50,000 lights took $took ms to stop"

# --- wave 3: batches, frames, patterns, configs, full disks, descriptors ------------------
# Each case is named W<n> after its defect in docs/RELIABILITY.md ("Wave 3").
mkdir -p w3 && cd w3 || exit 1
cp "$bunny" b.obj
tiny=(--width 8 --height 8 -q)
# W1: coordinates near the limit, and a camera framed out of Embree's range: errors, not aborts.
printf 'v 9e17 0 0\nv 0 9e17 0\nv 0 0 9e17\nf 1 2 3\n' >e17.obj
refused "W1 a vertex at 9e17" "beyond +-1e17" render e17.obj -o keep.exr "${tiny[@]}"
printf 'v 9e16 0 0\nv 0 9e16 0\nv 0 0 9e16\nf 1 2 3\n' >e16.obj
timeout 20 "$bin" render e16.obj -o e16.exr "${tiny[@]}" 2>stderr && [ -s e16.exr ] && pass \
  || fail "W1: a mesh at 9e16 does not render: $(cat stderr)"
refused "W1 a camera framed beyond Embree's range" "the scene is too large to frame" \
  render e16.obj -o keep.exr --fov 0.1 --fit 100 "${tiny[@]}"
printf '{"camera": {"frame": {"fit": 100}, "fov": 0.1}, "meshes": [{"file": "e16.obj"}],\n "lights": [{"type": "rect", "corner": [0, 1e16, 0], "edge_u": [1e15, 0, 0], "edge_v": [0, 0, 1e15], "radiance": [1, 1, 1]}]}\n' >e16.json
"$bin" render e16.json -o keep.exr "${tiny[@]}" >/dev/null 2>stderr
rc=$?
[ $rc -eq 1 ] || [ $rc -eq 0 ] && pass || fail "W1: a framed JSON camera exits $rc: $(cat stderr)"
# W2, W17, W18: one pattern expander; substituted text is never scanned again.
cp b.obj '{stem}.obj' && cp b.obj 'x{stem}.obj' && cp b.obj 'h#.obj'
mkdir -p out
timeout -k 2 20 "$bin" render '{stem}.obj' 'x{stem}.obj' b.obj -o 'out/{stem}.exr' "${tiny[@]}" 2>stderr
rc=$?
[ $rc -eq 0 ] && [ -s 'out/{stem}.exr' ] && [ -s 'out/x{stem}.exr' ] && [ -s out/b.exr ] && pass \
  || fail "W2: an input named with the pattern exits $rc (124: a hang): $(ls out) $(cat stderr)"
rm -rf out && mkdir out
"$bin" render b.obj -o 'out/{stem}.exr' "${tiny[@]}" && [ -s out/b.exr ] && pass \
  || fail "W17: one input takes {stem} literally: $(ls out)"
"$bin" render 'h#.obj' -o 'out/##_{stem}.exr' --frames 0:1 --turntable 4 "${tiny[@]}" \
  && [ -s 'out/00_h#.exr' ] && [ -s 'out/01_h#.exr' ] && pass || fail "W18: a # in a stem took the frame: $(ls out)"
cp b.obj '...obj'
refused "W18 a stem of '..'" "its stem '..' cannot name an output" render '...obj' -o 'out/{stem}/x.exr' "${tiny[@]}"
# W3, W9: the files a config reads are inputs; a FIFO among them is refused, not waited on.
cp "$here/ocio/lut.ocio" "$here/ocio/lut.spi1d" .
cp lut.spi1d lut.before
sed 's/lut.spi1d/fifo.spi1d/' lut.ocio >fifo.ocio && mkfifo fifo.spi1d
refused "W3 a FIFO LUT in render --png" "fifo.spi1d: not a regular file (a FIFO)" \
  render b.obj -o keep.exr --png keep.png --config fifo.ocio "${tiny[@]}"
"$bin" render b.obj -o lin.exr "${tiny[@]}"
refused "W3 a FIFO LUT in color" "fifo.spi1d: not a regular file (a FIFO)" \
  color lin.exr keep.png --config fifo.ocio --display sRGB
refused "W9 stats over a config's LUT" "lut.spi1d: is an input of this run" \
  render b.obj -o keep.exr --png keep.png --config lut.ocio --stats lut.spi1d "${tiny[@]}"
cmp -s lut.spi1d lut.before && pass || fail "W9: the LUT was replaced"
# W8: a config given without --png is still an input.
cp lut.ocio config.before
refused "W8 stats over an unused config" "lut.ocio: is an input of this run" \
  render b.obj -o keep.exr --config lut.ocio --stats lut.ocio "${tiny[@]}"
cmp -s lut.ocio config.before && pass || fail "W8: the config was replaced"
# W4, W7: every output of every batch item against every input and each other, before work.
"$bin" convert b.obj m.ply -q && cp b.obj m.obj && cp m.obj m.before
refused "W4 a batch item's stats over another item" "m.obj: is an input of this run" \
  render m.ply m.obj -o '{stem}.exr' --stats '{stem}.obj' "${tiny[@]}"
cmp -s m.obj m.before && pass || fail "W4: the input m.obj was replaced"
[ ! -e m.exr ] && pass || fail "W4: the batch rendered before failing"
mkdir -p a b out7 && cp b.obj a/m.obj && cp b.obj b/m.obj
refused "W7 two batch items, one output" "is the output of both a/m.obj and b/m.obj" \
  render a/m.obj b/m.obj -o 'out7/{stem}.exr' "${tiny[@]}"
[ -z "$(ls out7)" ] && pass || fail "W7: the batch wrote $(ls out7)"
# W10: one new file named two ways.
rm -f x.exr y.png
refused "W10 an output by its absolute path" "also given as output" render b.obj -o x.exr --stats "$PWD/x.exr" "${tiny[@]}"
ln -sfn . self
refused "W10 an output through a link to its directory" "also given as output" \
  render b.obj -o keep.exr --png y.png --stats self/y.png "${tiny[@]}"
[ ! -e x.exr ] && [ ! -e y.png ] && pass || fail "W10: a file was written"
# W5, W6: a full disk (the one checked write, made to fail) leaves every output as it was.
"$bin" render b.obj -o x.exr "${tiny[@]}" && ln -f x.exr x_link.exr && cp x.exr x.before
PENUMBRA_TEST_WRITE_LIMIT=1000 "$bin" render b.obj -o x.exr --width 256 -q 2>stderr
rc=$?
[ $rc -eq 1 ] && grep -q "No space left on device" stderr && pass || fail "W5: a full disk exits $rc: $(cat stderr)"
cmp -s x.exr x.before && cmp -s x_link.exr x.before && pass || fail "W5: the hard-linked output was changed"
"$bin" convert "$data/meshes/dragon_vrip_res4.ply" d.ply -q && cp d.ply d.before
for out in d.ply d.obj; do
  [ -e $out ] || printf 'good' >$out
  cp $out out.before
  encoding=$([ $out = d.ply ] && echo --ascii)
  PENUMBRA_TEST_WRITE_LIMIT=4096 "$bin" convert "$data/meshes/dragon_vrip_res4.ply" $out $encoding -q 2>stderr
  rc=$?
  [ $rc -eq 1 ] && grep -q "No space left on device" stderr && pass || fail "W6: convert to $out on a full disk exits $rc"
  cmp -s $out out.before && pass || fail "W6: $out was replaced by a truncated file"
done
ls -a | grep -q 'penumbra-tmp-' && fail "W5/W6: a temporary was left behind" || pass
# W11 is in mpi_test.sh (ranks that read different files under one name).
# W12: a failed write to stdout is an error.
"$bin" info b.obj --json >&- 2>stderr
rc=$?
[ $rc -eq 1 ] && grep -q "cannot write to standard output" stderr && pass || fail "W12: info >&- exits $rc"
"$bin" compare lin.exr lin.exr --json >&- 2>/dev/null
rc=$?
[ $rc -eq 4 ] && pass || fail "W12: compare >&- exits $rc, not 4"
if [ "$(id -u)" = 0 ]; then
  mknod full c 1 7  # a private /dev/full
  "$bin" info --json b.obj >full 2>/dev/null
  rc=$?
  [ $rc -eq 1 ] && pass || fail "W12: info > a full device exits $rc"
  "$bin" compare lin.exr lin.exr --json >full 2>/dev/null
  rc=$?
  [ $rc -eq 4 ] && pass || fail "W12: compare > a full device exits $rc"
fi
# W13: radiances that overflow together are refused, naming what; no NaN or Inf is written.
sed "s#\.\./meshes/#$data/meshes/#g" "$data/scenes/default.json" >scene.json
python3 - <<'EOF2'
import json
s = json.load(open("scene.json"))
bright = json.loads(json.dumps(s))
bright["lights"][0]["radiance"] = [3e38, 3e38, 3e38]
json.dump(bright, open("bright.json", "w"))
sky = json.loads(json.dumps(s))
sky["sky"] = [3e38, 3e38, 3e38]
json.dump(sky, open("sky.json", "w"))
EOF2
refused "W13 rect radiance 3e38" "bright.json: /lights/0/radiance" render bright.json -o keep.exr "${tiny[@]}"
refused "W13 a sky of 3e38" "sky.json: /sky" render sky.json -o keep.exr "${tiny[@]}"
make_exr big-sky.exr 8 4 3e38 3e38 3e38 && make_exr e10-sky.exr 8 4 1e10 1e10 1e10
refused "W13 a sky map of 3e38 texels" "the sky map's largest texel" render b.obj -o keep.exr --sky-map big-sky.exr "${tiny[@]}"
refused "W13 --sky 1e30 times a map of 1e10" "beyond 1e30" render b.obj -o keep.exr --sky 1e30 --sky-map e10-sky.exr "${tiny[@]}"
# W14: ascii STL tokens as strict as OBJ's.
stl() { printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex %s\nvertex 0 1 0\n%bendloop\nendfacet\nendsolid t\n' "$1" "$2" >"$3"; }
stl "nan 0 0" "" nan.stl && refused "W14 an STL vertex 'nan'" "nan.stl: line 5: vertex coordinate 'nan' is not a finite number" render nan.stl -o keep.exr "${tiny[@]}"
stl "inf 0 0" "" inf.stl && refused "W14 an STL vertex 'inf'" "line 5: vertex coordinate 'inf'" render inf.stl -o keep.exr "${tiny[@]}"
stl "abc 0 0" "" abc.stl && refused "W14 an STL vertex 'abc'" "line 5: vertex coordinate 'abc'" render abc.stl -o keep.exr "${tiny[@]}"
stl "0.5x 0 0" "" half.stl && refused "W14 an STL vertex '0.5x'" "line 5: vertex coordinate '0.5x'" render half.stl -o keep.exr "${tiny[@]}"
stl "1 0 0" "vertex 1 1 0\n" quad.stl && refused "W14 a facet of 4 vertices" "quad.stl: line 8: a facet's loop has 4 vertices" render quad.stl -o keep.exr "${tiny[@]}"
# W15: frame numbers beyond int are refused, not wrapped.
for frames in 4294967295:4294967296 99999999999999999999:99999999999999999999 -2147483648:-2147483648 1e3:2000 0x10:20; do
  "$bin" render b.obj -o 'frame_#.exr' --frames $frames "${tiny[@]}" >/dev/null 2>stderr
  rc=$?
  [ $rc -eq 2 ] && pass || fail "W15: --frames $frames exits $rc, not 2: $(cat stderr)"
done
ls frame_* >/dev/null 2>&1 && fail "W15: a frame was written: $(ls frame_*)" || pass
# W16: --half clamps values beyond 65504 and says how many; no infinity is written.
"$bin" render b.obj -o half.exr --half --sky 1e6 --width 8 --height 8 2>stderr >/dev/null
grep -q "values beyond half's range clamped to +-65504" stderr && pass || fail "W16: no warning: $(cat stderr)"
"$bin" compare half.exr half.exr --fail 0 >/dev/null && pass || fail "W16: the half EXR holds infinities"
"$bin" render b.obj -o keep.exr --half --sky 1e6 --strict "${tiny[@]}" 2>/dev/null && fail "W16: --strict passed the clamp" || pass
# W19: closed standard descriptors: every mesh read still works.
for redirect in '<&-' '>&-' '2>&-'; do
  rm -f y.exr
  eval "\"$bin\" render b.obj -o y.exr ${tiny[*]} $redirect" 2>/dev/null
  rc=$?
  [ $rc -eq 0 ] && [ -s y.exr ] && pass || fail "W19: render with $redirect exits $rc"
  eval "\"$bin\" convert b.obj y.ply -q $redirect" 2>/dev/null && [ -s y.ply ] && pass || fail "W19: convert with $redirect"
  rm -f y.ply
done
"$bin" info b.obj <&- 2>stderr | grep -q "faces 3674" && pass || fail "W19: info with <&-: $(cat stderr)"
# W20: Ctrl-C in a batch: 130, said once, the finished inputs kept.
printf '#!/bin/sh\nexec sleep 60\n' >slow-reader && chmod +x slow-reader
mkdir -p out20 && cp "$data/meshes/blender_scene.glb" first.glb  # glTF: not read by the helper
PENUMBRA_MESH_READER=$PWD/slow-reader "$bin" render first.glb b.obj m.obj -o 'out20/{stem}.exr' "${tiny[@]}" 2>stderr &
interrupt $! 2
[ $rc -eq 130 ] && pass || fail "W20: a cancelled batch exits $rc, not 130"
[ "$(grep -c cancelled stderr)" -eq 1 ] && pass || fail "W20: 'cancelled' said $(grep -c cancelled stderr) times"
[ -s out20/first.exr ] && [ ! -e out20/b.exr ] && pass || fail "W20: the finished input's output was not kept: $(ls out20)"
# W21: SIGHUP and SIGQUIT as SIGTERM; a killed run's temporaries are removed by the next run.
for signal in HUP QUIT TERM; do
  printf 'good' >keep.obj
  PENUMBRA_MESH_READER=$PWD/slow-reader "$bin" convert "$data/meshes/dragon_vrip_res4.ply" keep.obj -q 2>stderr &
  pid=$!
  sleep 0.5
  kill -$signal $pid
  wait $pid
  rc=$?
  [ $rc -eq 130 ] && pass || fail "W21: convert under SIG$signal exits $rc, not 130"
  sleep 0.2
  pgrep -f "$PWD/slow-reader" >/dev/null && { fail "W21: SIG$signal left the reader running"; pkill -f "$PWD/slow-reader"; } || pass
  [ "$(cat keep.obj)" = good ] && pass || fail "W21: SIG$signal touched the output"
done
host=$(python3 -c 'import socket
h = 2166136261
for c in socket.gethostname().encode(): h = ((h ^ c) * 16777619) & 0xffffffff
print("%08x" % h)')
dead=999999
while kill -0 $dead 2>/dev/null; do dead=$((dead + 1)); done
mkdir -p stale && printf 'partial' >"stale/.out.penumbra-tmp-$host-$dead-0.exr" && printf 'other' >stale/.notes
"$bin" render b.obj -o stale/out.exr "${tiny[@]}"
[ ! -e "stale/.out.penumbra-tmp-$host-$dead-0.exr" ] && [ -e stale/.notes ] && pass \
  || fail "W21: a killed run's temporary was not removed: $(ls -a stale)"
# W22: a path whose temporary would not fit PATH_MAX is refused at the start.
deep=$PWD
while [ ${#deep} -lt 3900 ]; do deep=$deep/$(printf 'd%.0s' $(seq 1 200)); mkdir -p "$deep"; done
long=$deep/$(printf 'n%.0s' $(seq 1 $((4076 - ${#deep})))).exr
start=$(now_ms)
refused "W22 a path whose temporary is too long" "its temporary file's path" render b.obj -o "$long" --integrator brute --spp 100000 -q
[ $(($(now_ms) - start)) -lt 3000 ] && pass || fail "W22: the long path was found only after rendering"
# Also found: a sky map that is not 2:1 is said.
make_exr square-sky.exr 8 8 1 1 1
"$bin" render b.obj -o sky.exr --sky-map square-sky.exr --width 8 --height 8 2>stderr >/dev/null
grep -q "not 2:1" stderr && pass || fail "A1: a square sky map is not said: $(cat stderr)"
cd ..

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
