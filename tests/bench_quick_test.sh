#!/usr/bin/env bash
# The benchmark suite's quick mode on one scene: the table is produced and its metrics are sane
# (the reference against itself is 0; brute force at 100 samples has a finite error > 0).
# No timing is asserted. usage: bench_quick_test.sh PENUMBRA_BENCH PENUMBRA SOURCE_DIR
set -u
bench=$1; penumbra=$2; src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$src" || exit 1
"$bench" --quick --scenes bunny-teapot-linear --report "$work/report.md" --images "$work/img" --cache "$work/cache" \
  >"$work/out" 2>&1 || { cat "$work/out"; echo "bench failed"; exit 1; }
fail=0; pass=0
check() { if eval "$2"; then pass=$((pass + 1)); else echo "FAIL: $1"; fail=$((fail + 1)); fi; }
row() { grep "^| $1 |" "$work/report.md"; }
check "report has a brute-100 row" '[ -n "$(row brute-100)" ]'
check "report has an adaptive row" '[ -n "$(row adaptive)" ]'
rmse=$(row brute-100 | awk -F'|' '{gsub(/ /, "", $5); print $5}')
check "brute-100 RMSE ($rmse) is finite and > 0" 'awk -v r="$rmse" "BEGIN { exit !(r + 0 > 0 && r + 0 < 1e30) }"'
ref=$(ls "$work"/cache/*.exr | head -n 1)
self=$("$penumbra" compare "$ref" "$ref" --json)
check "reference against itself is 0 ($self)" 'echo "$self" | grep -q "\"rmse\":0.0"'
for f in renders errors tests penumbra-crop; do
  check "picture $f written" '[ -s "$work/img/bunny-teapot-linear-quick-$f.png" ]'
done
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
