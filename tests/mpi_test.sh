#!/usr/bin/env bash
# Renders across processes with mpirun (app/distributed/world.h): the image is bit for bit the
# single-process one, the statistics list the ranks, and a rank that fails or is killed ends
# the job with a non-zero exit, its cause, and no file at the target path.
#   mpi_test.sh PENUMBRA_BINARY DATA_DIR
set -uo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# CI runs as root; Open MPI refuses to unless told.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OCIO=
failures=0
pass() { :; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
mpi() { mpirun -n 3 --oversubscribe "$@"; }

# One frame: three ranks of one thread against one process of two threads.
for input in "$data/scenes/default.json" "$data/meshes/bunny.obj"; do
  name=$(basename "$input")
  "$bin" render "$input" -o "$work/one.exr" --width 96 --threads 2 -q || fail "$name: single render"
  if mpi "$bin" render "$input" -o "$work/three.exr" --png "$work/three.png" --width 96 --threads 1 \
       --stats "$work/three.json" -q 2>"$work/stderr"; then
    cmp -s "$work/one.exr" "$work/three.exr" && pass || fail "$name: 3 ranks differ from 1 process"
    "$bin" compare "$work/three.exr" "$work/one.exr" | grep -q "^RMSE *0$" && pass \
      || fail "$name: RMSE is not 0"
    [ "$(grep -c '"rank":' "$work/three.json")" -eq 3 ] && pass || fail "$name: stats do not list 3 ranks"
    grep -q '"waiting_seconds"' "$work/three.json" && grep -q '"bytes_sent"' "$work/three.json" && pass \
      || fail "$name: stats lack the ranks' waiting and bytes"
    [ -s "$work/three.png" ] && pass || fail "$name: no PNG"
  else
    fail "$name: mpirun render failed: $(cat "$work/stderr")"
  fi
  rm -f "$work"/three.* "$work/one.exr"
done

# A budget: its render goes in waves, each next one's value chosen from the tests of all
# ranks, the same on every rank: the image is the single process's, bit for bit.
"$bin" render "$data/scenes/default.json" -o "$work/one.exr" --width 320 --budget 10 --threads 2 -q \
  || fail "single-process budget render"
if mpi "$bin" render "$data/scenes/default.json" -o "$work/three.exr" --width 320 --budget 10 \
     --threads 1 --stats "$work/three.json" -q 2>"$work/stderr"; then
  cmp -s "$work/one.exr" "$work/three.exr" && pass || fail "budget: 3 ranks differ from 1 process"
  [ "$(grep -c '"tests_per_pixel"' "$work/three.json")" -ge 5 ] && grep -q '"waves"' "$work/three.json" \
    && pass || fail "budget: the stats lack the waves"
else
  fail "mpirun budget render failed: $(cat "$work/stderr")"
fi
rm -f "$work"/three.* "$work/one.exr"

# Frames: --frames 0:4 of a turntable, each frame the single process's, bit for bit.
"$bin" render "$data/meshes/bunny.obj" -o "$work/one_##.exr" --turntable 8 --frames 0:4 --width 48 -q \
  || fail "single-process frames"
if mpi "$bin" render "$data/meshes/bunny.obj" -o "$work/three_##.exr" --turntable 8 --frames 0:4 \
     --width 48 --threads 1 -q 2>"$work/stderr"; then
  for f in 00 01 02 03 04; do
    cmp -s "$work/one_$f.exr" "$work/three_$f.exr" && pass || fail "frame $f differs across ranks"
  done
else
  fail "mpirun --frames failed: $(cat "$work/stderr")"
fi

# A batch: the inputs are the work items; each output is the single process's.
mkdir "$work/b1" "$work/b3"
batch=("$data/meshes/bunny.obj" "$data/meshes/teapot.obj" "$data/meshes/dragon_vrip_res4.ply")
"$bin" render "${batch[@]}" -o "$work/b1/{stem}.exr" --width 48 -q || fail "single-process batch"
if mpi "$bin" render "${batch[@]}" -o "$work/b3/{stem}.exr" --width 48 --threads 1 -q 2>"$work/stderr"; then
  for f in bunny teapot dragon_vrip_res4; do
    cmp -s "$work/b1/$f.exr" "$work/b3/$f.exr" && pass || fail "batch output $f differs across ranks"
  done
else
  fail "mpirun batch failed: $(cat "$work/stderr")"
fi
# A failing input is said by name; the others are written; the exit says some failed.
printf 'v 0 0 0\nf 1 2 3\n' >"$work/broken.obj"
rm -f "$work"/b3/*
if mpi "$bin" render "$work/broken.obj" "${batch[@]}" -o "$work/b3/{stem}.exr" --width 48 --threads 1 -q \
     2>"$work/stderr"; then
  fail "a batch with a broken input exited 0"
else
  grep -q "broken.obj: the file declares" "$work/stderr" && pass || fail "the broken input is not named"
  grep -q "1 of 4 inputs failed" "$work/stderr" && pass || fail "no summary of the failures"
  for f in bunny teapot dragon_vrip_res4; do [ -s "$work/b3/$f.exr" ] && pass || fail "batch output $f missing"; done
fi

# A bad input fails on every rank: an error naming it, a non-zero exit, nothing written.
printf '{ "camera": ' >"$work/broken.json"
if mpi "$bin" render "$work/broken.json" -o "$work/bad.exr" -q 2>"$work/stderr"; then
  fail "a broken scene rendered across ranks"
else
  grep -q "broken.json: line 1" "$work/stderr" && pass || fail "broken scene: $(head -c 400 "$work/stderr")"
fi
[ ! -e "$work/bad.exr" ] && pass || fail "a failed distributed render wrote its output"

# A rank killed mid-render: the job ends, non-zero, saying which rank and why; no file at the
# target path, none half-written beside it. The job would take about 12 s (at 128 pixels wide
# it took 1.4 s on an idle machine, and could end before the kill a second after rank 1 starts).
mkdir "$work/out"
mpi "$bin" render "$data/meshes/bunny.obj" -o "$work/out/killed.exr" --integrator brute \
  --light-samples 4000 --width 512 --threads 1 -q 2>"$work/stderr" &
job=$!
victim=""
for _ in $(seq 1 100); do
  for pid in $(pgrep -f "penumbra render $data/meshes/bunny.obj -o $work/out/killed.exr"); do
    if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1"; then
      victim=$pid
    fi
  done
  [ -n "$victim" ] && break
  sleep 0.1
done
if [ -z "$victim" ]; then
  fail "rank 1 never started"
  kill "$job" 2>/dev/null
else
  sleep 1
  kill -9 "$victim"
fi
wait "$job"
rc=$?
[ "$rc" -ne 0 ] && pass || fail "a killed rank's job exited 0"
grep -Eiq "rank 1.*(signal 9|killed)|killed.*rank 1" "$work/stderr" && pass \
  || fail "the killed rank is not named: $(head -c 600 "$work/stderr")"
[ -n "${SHOW:-}" ] && cat "$work/stderr"
[ -z "$(ls -A "$work/out")" ] && pass || fail "a killed job left files: $(ls -A "$work/out")"

# SIGINT to mpirun: every rank stops, no file is written (Open MPI's mpirun exits with its own
# non-zero status, not the ranks' 130).
# (A background job of a script starts with SIGINT ignored, and mpirun keeps it so: it is
# started with the default action back.)
mkdir "$work/int"
python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' \
  mpirun -n 3 --oversubscribe "$bin" render "$data/meshes/bunny.obj" -o "$work/int/cut.exr" --integrator brute \
  --light-samples 100000 --width 128 --threads 1 -q 2>"$work/stderr" &
job=$!
sleep 2
kill -INT "$job"
wait "$job"
rc=$?
[ "$rc" -ne 0 ] && pass || fail "SIGINT to mpirun exited 0"
[ -z "$(ls -A "$work/int")" ] && pass || fail "SIGINT left files: $(ls -A "$work/int")"

# W11 (docs/RELIABILITY.md): ranks that read other contents under the same name (shared storage
# out of sync) fail before rendering, naming the rank and the file; a rank's bad input is said
# as that rank's error, not as a cancel of rank 0. Each rank runs in a directory of its own.
mkdir -p "$work/rank0" "$work/rank1"
cp "$data/meshes/bunny.obj" "$work/rank0/m.obj"
cp "$data/meshes/teapot.obj" "$work/rank1/m.obj"
per_rank() {
  mpirun -n 2 --oversubscribe sh -c 'cd "$0/rank$OMPI_COMM_WORLD_RANK" && exec "$1" render m.obj -o out.exr --width 16 --threads 1 -q' \
    "$work" "$bin" 2>"$work/stderr"
}
per_rank && fail "W11: ranks with different meshes exited 0" || pass
grep -q "rank 1 read other contents than rank 0 under the name m.obj" "$work/stderr" && pass \
  || fail "W11: the rank and file are not named: $(head -c 600 "$work/stderr")"
[ ! -e "$work/rank0/out.exr" ] && pass || fail "W11: an image was written"
printf 'v 0 0 0\nv 1 0 0\nf 1 2 7\n' >"$work/rank1/m.obj"
per_rank && fail "W11: a rank's bad input exited 0" || pass
grep -q "rank 1: .*m.obj" "$work/stderr" && ! grep -q cancelled "$work/stderr" && pass \
  || fail "W11: rank 1's bad input is not said as its error: $(head -c 600 "$work/stderr")"
cp "$data/meshes/bunny.obj" "$work/rank1/m.obj"
# An output that fails its check on rank 0 ends every rank (rank 1 once waited for it forever).
timeout -k 5 60 mpirun -n 2 --oversubscribe "$bin" render "$data/meshes/bunny.obj" -o "$work/nodir/o.exr" -q 2>"$work/stderr"
rc=$?
[ $rc -ne 0 ] && [ $rc -ne 124 ] && [ $rc -ne 137 ] && grep -q "does not exist" "$work/stderr" && pass \
  || fail "a failed output check under mpirun exits $rc (124: a hang): $(head -c 300 "$work/stderr")"
per_rank && [ -s "$work/rank0/out.exr" ] && pass || fail "W11: ranks with the same mesh failed: $(head -c 600 "$work/stderr")"

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "mpi: all passed"
