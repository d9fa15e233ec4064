#!/usr/bin/env bash
# The build's property test at full count (issue #12; CTest runs 24 seeds in-process as
# build_property_test): COUNT random valid annotation files and drawings
# (tests/pipeline/build/random_annotations.h), each built by `creatureshop build --no-inpaint`.
# Every build must exit 0, and report.json's mesh must be closed, manifold, consistently
# oriented, one piece and free of self-intersections.
#
#   bash scripts/property-test.sh [COUNT] [FIRST_SEED] [JOBS]    (default 500 0 2)
#
# Uses the build tree's binaries (cmake --preset release && cmake --build --preset release
# first). Prints one line per failure and a summary: builds passed, parts, parts whose
# annotations gave way, and how often each fallback fired. Inputs and logs of failures stay in
# out/property/failed/. Exits 1 when any build failed.
set -euo pipefail
cd "$(dirname "$0")/.."
count="${1:-500}" first="${2:-0}" jobs="${3:-2}"
bin="${BUILD_DIR:-build}/bin"
for tool in creatureshop cs-random-annotations; do
  if [ ! -x "$bin/$tool" ]; then
    echo "property-test: $bin/$tool is missing: build first" >&2
    exit 2
  fi
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failed_dir="out/property/failed"
rm -rf "$failed_dir"
mkdir -p "$failed_dir"
"$bin/cs-random-annotations" --first "$first" --count "$count" --out "$work/in"

# build_one SEED: prints "SEED ok" or "SEED FAIL why".
build_one() {
  local seed="$1" out="$work/out/$1"
  local status=0
  "$bin/creatureshop" build --image "$work/in/$seed.png" --annotations "$work/in/$seed.json" \
    --out "$out" --no-inpaint --quiet >"$work/$seed.log" 2>&1 || status=$?
  if ((status != 0)); then
    echo "$seed FAIL exit $status: $(tail -1 "$work/$seed.log")"
    return
  fi
  local mesh
  mesh="$(sed -n '/"mesh": {/,/}/p' "$out/report.json" | head -12 | tr -d ' \n')"
  for want in '"closed":true' '"manifold":true' '"self_intersections":0,' '"components":1,' \
    '"consistently_oriented":true'; do
    if [[ "$mesh" != *"$want"* ]]; then
      echo "$seed FAIL report.json mesh: $mesh"
      return
    fi
  done
  grep -o '"step": "[^"]*"\|"stage": "[^"]*"\|"annotations_weakened": [a-z]*' "$out/report.json" \
    >"$work/$seed.steps" || true
  rm -rf "$out"
  echo "$seed ok"
}
export -f build_one
export bin work

start=$(date +%s)
seq "$first" $((first + count - 1)) | xargs -P "$jobs" -I{} bash -c 'build_one {}' >"$work/results"
seconds=$(($(date +%s) - start))
failures=$(grep -c FAIL "$work/results" || true)
grep FAIL "$work/results" | sort -n || true
for seed in $(grep FAIL "$work/results" | cut -d' ' -f1); do
  cp "$work/in/$seed.json" "$work/in/$seed.png" "$work/$seed.log" "$failed_dir/"
done

parts=$(grep -h -o '{"name":' "$work"/in/*.json | wc -l || true)
weakened=$(cat "$work"/*.steps 2>/dev/null | grep -c '"annotations_weakened": true' || true)
echo "property-test: $((count - failures)) of $count builds passed (seeds $first..$((first + count - 1)), ${seconds} s, $jobs jobs)"
echo "property-test: $parts parts, $weakened with an annotation that gave way"
echo "property-test: fallbacks fired (numbers as N):"
cat "$work"/*.steps 2>/dev/null | grep '"step"' | sed 's/"step": //; s/-\{0,1\}[0-9][0-9.]*/N/g' |
  sort | uniq -c | sort -rn || true
[ "$failures" -eq 0 ]
