#!/usr/bin/env bash
# Quick start, first command: installs the dependencies, builds Release and runs the main job
# (creatureshop build) on the bundled example. The result lands in out/pig/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release
build/bin/creatureshop build --image examples/pig/drawing.png \
  --annotations examples/pig/annotations.json --out out/pig
echo "demo: wrote $(ls out/pig | tr '\n' ' ')in out/pig/"
