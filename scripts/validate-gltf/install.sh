#!/usr/bin/env bash
# Installs the pinned Khronos glTF validator (package-lock.json) into scripts/validate-gltf/
# node_modules. The one npm step of the project: install-deps.sh and the exporter test call it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v node >/dev/null || { echo "validate-gltf: node 20 and npm are required" >&2; exit 1; }
version_of() { node -p "$1" 2>/dev/null || true; }
pinned=$(version_of "require('$here/package-lock.json').packages['node_modules/gltf-validator'].version")
present=$(version_of "require('$here/node_modules/gltf-validator/package.json').version")
[[ -n "$pinned" && "$pinned" == "$present" ]] && exit 0
npm ci --prefix "$here" --no-audit --no-fund --ignore-scripts --loglevel=error >&2
