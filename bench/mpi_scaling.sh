#!/usr/bin/env bash
# One frame across processes: 1 rank x 2 threads against 2 ranks x 1 thread, per bench scene,
# alternately (best of --repeat). "Render" is the tiles' phase (the longest rank's busy time);
# "end to end" the whole command, where every rank loads the scene and builds its BVH itself.
#   bench/mpi_scaling.sh [--size 768] [--repeat 3] [SCENE...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/app/penumbra"
size=768 repeat=3
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=("$root"/data/scenes/bench/*.json)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "| scene | render s, 1x2 / 2x1 | render throughput, 2x1 over 1x2 | end to end s, 1x2 / 2x1 | end to end | tiles rank 0 / 1 | bytes sent to rank 0 |"
echo "|---|---:|---:|---:|---:|---:|---:|"
for scene in "${scenes[@]}"; do
  best1r=1e9 best1e=1e9 best2r=1e9 best2e=1e9 tiles="" bytes=""
  for _ in $(seq "$repeat"); do
    s=$(date +%s.%N)
    "$bin" render "$scene" -o "$work/a.exr" --width "$size" --height "$size" --threads 2 -q --stats "$work/a.json"
    e=$(echo "$(date +%s.%N) - $s" | bc)
    r=$(python3 -c "import json;print(json.load(open('$work/a.json'))['seconds']['render'])")
    best1r=$(python3 -c "print(min($best1r,$r))"); best1e=$(python3 -c "print(min($best1e,$e))")
    s=$(date +%s.%N)
    mpirun -n 2 "$bin" render "$scene" -o "$work/b.exr" --width "$size" --height "$size" --threads 1 -q --stats "$work/b.json"
    e=$(echo "$(date +%s.%N) - $s" | bc)
    read -r r tiles bytes < <(python3 -c "
import json; j=json.load(open('$work/b.json')); rs=j['ranks']
print(max(x['busy_seconds'] for x in rs), '/'.join(str(x['tiles']) for x in rs), sum(x['bytes_sent'] for x in rs if x['rank']))")
    best2r=$(python3 -c "print(min($best2r,$r))"); best2e=$(python3 -c "print(min($best2e,$e))")
    cmp -s "$work/a.exr" "$work/b.exr" || { echo "$scene: 2 ranks differ from 1" >&2; exit 1; }
  done
  python3 -c "
print('| $(basename "$scene") | %.3f / %.3f | %.2f | %.3f / %.3f | %.2f | $tiles | $bytes |' % ($best1r, $best2r, $best1r/$best2r, $best1e, $best2e, $best1e/$best2e))"
done
