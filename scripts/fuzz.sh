#!/usr/bin/env bash
# Fuzzes the annotation loader and the whole build under ASan + UBSan (assertions live, every UB
# report fatal; the pipeline library itself under ASan only).
#
#   bash scripts/fuzz.sh [SECONDS]   (default 60)
#
# Configures and builds the "fuzz" preset (clang, build-fuzz/), then runs libFuzzer:
#   annotations_fuzz  (tests/fuzz/annotations_fuzz.cpp) for SECONDS on a temporary copy of the
#                     seed corpus tests/fuzz/corpus (which is never modified), with
#                     tests/fuzz/annotations.dict;
#   polygon_fuzz      (tests/fuzz/polygon_fuzz.cpp, the Boost.Geometry predicates underneath)
#                     for SECONDS/3 (at least 5 s) from tests/fuzz/polygon_corpus (inputs that
#                     once failed, kept as regressions);
#   build_fuzz        (tests/fuzz/build_fuzz.cpp, the whole build from a fuzzed valid file) for
#                     BUILD_FUZZ_SECONDS (default 60), each input allowed 300 s, from the random
#                     seeds in tests/fuzz/build_corpus (each byte is a choice of the generator).
# Exits non-zero if any finds a crash, a sanitizer report, a leak, a timeout or a broken
# property; the failing input is then kept in build-fuzz/fuzz-artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || ((seconds < 1)); then
  echo "usage: $0 [SECONDS]" >&2
  exit 2
fi
polygon_seconds=$((seconds / 3 > 5 ? seconds / 3 : 5))
build_seconds="${BUILD_FUZZ_SECONDS:-60}"
if ! [[ "$build_seconds" =~ ^[0-9]+$ ]] || ((build_seconds < 1)); then
  echo "$0: BUILD_FUZZ_SECONDS must be a whole number of seconds" >&2
  exit 2
fi

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target annotations_fuzz polygon_fuzz build_fuzz

artifacts="$PWD/build-fuzz/fuzz-artifacts"
mkdir -p "$artifacts"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1"

failed=0
summary=()
# run NAME SECONDS CORPUS_DIR [libFuzzer options...]; TIMEOUT (default 10 s) per input and
# RSS_MB (default 2048) of memory.
run() {
  local name="$1" secs="$2" corpus="$3"
  shift 3
  echo "fuzz: $name for ${secs} s on $(find "$corpus" -type f | wc -l) seed files"
  set +e
  "build-fuzz/bin/$name" -max_total_time="$secs" -print_final_stats=1 -timeout="${TIMEOUT:-10}" \
    -rss_limit_mb="${RSS_MB:-2048}" -artifact_prefix="$artifacts/$name-" "$@" "$corpus" 2>&1 |
    tee "$work/$name.log"
  local status=${PIPESTATUS[0]}
  set -e
  local runs
  runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$name.log" | grep -o '[0-9]*$' || true)"
  if ((status != 0)); then
    failed=1
    summary+=("$name FAILED (exit status $status) after ${runs:-?} runs; input in $artifacts/")
  else
    summary+=("$name passed: ${runs:-?} runs in ${secs} s, no crash, corpus $(find "$corpus" -type f | wc -l) files")
  fi
}

cp -r tests/fuzz/corpus "$work/annotations-corpus"
run annotations_fuzz "$seconds" "$work/annotations-corpus" -max_len=65536 \
  -dict=tests/fuzz/annotations.dict
cp -r tests/fuzz/polygon_corpus "$work/polygon-corpus"
run polygon_fuzz "$polygon_seconds" "$work/polygon-corpus" -max_len=4096
cp -r tests/fuzz/build_corpus "$work/build-corpus"
TIMEOUT=300 RSS_MB=4096 run build_fuzz "$build_seconds" "$work/build-corpus" -max_len=2048 \
  -len_control=0

for line in "${summary[@]}"; do echo "fuzz: $line"; done
if ((failed)); then
  echo "fuzz: FAILED" >&2
  exit 1
fi
echo "fuzz: all fuzz targets passed"
