#!/usr/bin/env bash
# A real full disk (root only: a small tmpfs mounted for the test; skipped, exit 77, where the
# machine does not allow it). The output set's outputs are written completely or not at all:
# a render onto a hard-linked EXR and a convert onto an existing PLY fail with "No space left on
# device", exit 1, and leave the files as they were (docs/RELIABILITY.md, W5 and W6; the same
# cases run everywhere through PENUMBRA_TEST_WRITE_LIMIT in reliability_test.sh).
#   full_disk_test.sh PENUMBRA_BINARY DATA_DIR
set -u
bin=$1
data=$2
[ "$(id -u)" = 0 ] || { echo "skipped: not root"; exit 77; }
disk=$(mktemp -d)
mount -t tmpfs -o size=1m tmpfs "$disk" 2>/dev/null || { rmdir "$disk"; echo "skipped: cannot mount a tmpfs"; exit 77; }
work=$(mktemp -d)
trap 'umount "$disk"; rmdir "$disk"; rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
small=(--width 16 --height 16 -q)

"$bin" render "$data/meshes/bunny.obj" -o "$disk/x.exr" "${small[@]}" || fail "setup render"
ln "$disk/x.exr" "$disk/x_link.exr"

before=$work/x.before
cp "$disk/x.exr" "$before"
"$bin" convert "$data/meshes/bunny.obj" "$disk/m.ply" --ascii -q || fail "setup convert"
mply=$work/m.before
cp "$disk/m.ply" "$mply"
# Fill the disk, leaving 8 KB: less than either output needs.
dd if=/dev/zero of="$disk/filler" bs=4k count=1000 2>/dev/null
rm -f "$disk/filler"
avail=$(($(stat -f -c '%a*%S' "$disk")))
dd if=/dev/zero of="$disk/filler" bs=1024 count=$((avail / 1024 - 8)) 2>/dev/null

"$bin" render "$data/meshes/bunny.obj" -o "$disk/x.exr" --width 256 -q 2>stderr.txt
rc=$?
[ $rc -eq 1 ] && grep -q "No space left on device" stderr.txt || fail "render onto a full disk exits $rc: $(head -c 300 stderr.txt)"
cmp -s "$disk/x.exr" "$before" && cmp -s "$disk/x_link.exr" "$before" || fail "the hard-linked EXR was changed"
"$bin" convert "$data/meshes/dragon_vrip_res4.ply" "$disk/m.ply" --ascii -q 2>stderr.txt
rc=$?
[ $rc -eq 1 ] && grep -q "No space left on device" stderr.txt || fail "convert onto a full disk exits $rc: $(head -c 300 stderr.txt)"
cmp -s "$disk/m.ply" "$mply" || fail "the PLY was replaced"
"$bin" convert "$data/meshes/dragon_vrip_res4.ply" "$disk/new.obj" -q 2>stderr.txt
rc=$?
[ $rc -eq 1 ] && [ ! -e "$disk/new.obj" ] || fail "a new OBJ onto a full disk exits $rc, exists: $(ls "$disk")"
ls -a "$disk" | grep -q 'penumbra-tmp-' && fail "a temporary was left: $(ls -a "$disk")"
[ $failures -eq 0 ] && echo "full disk: all passed"
[ $failures -eq 0 ]
