#!/usr/bin/env bash
# Quick start, second command: builds and runs the whole test suite with CTest, then the fuzz
# targets under sanitizers (scripts/fuzz.sh: the annotation loader for FUZZ_SECONDS, default 60,
# the polygon predicates, and the whole build for BUILD_FUZZ_SECONDS, default 60).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release
ctest --preset release
if [[ -x scripts/fuzz.sh ]]; then
  bash scripts/fuzz.sh "${FUZZ_SECONDS:-60}"
fi
